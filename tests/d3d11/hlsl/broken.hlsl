// For scripts/cross_build_windows.sh: a shader that does not compile, so that the build-time
// compile (cmake/FluidDxbc.cmake) is seen to stop with the file and the compiler's message.
#include "common.hlsli"
[numthreads(256, 1, 1)] void main() { undefined_thing = 1; }
