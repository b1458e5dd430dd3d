# Cross-compiling for 64-bit Windows on Debian with mingw-w64 (POSIX threads: std::thread and
# OpenMP work), packages g++-mingw-w64-x86-64-posix and mingw-w64-x86-64-dev. Used by
# scripts/cross_build_windows.sh:
#   cmake -S . -B build-mingw -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/mingw-w64.cmake \
#         -DFLUID_BUILD_D3D11=ON -DFLUID_BUILD_VULKAN=OFF -DFLUID_WITH_PNG=OFF
# Executables are linked statically (libstdc++, libgomp, winpthread), so a .exe runs alone.
set(CMAKE_SYSTEM_NAME Windows)
set(CMAKE_SYSTEM_PROCESSOR x86_64)

set(CMAKE_C_COMPILER x86_64-w64-mingw32-gcc-posix)
set(CMAKE_CXX_COMPILER x86_64-w64-mingw32-g++-posix)
set(CMAKE_RC_COMPILER x86_64-w64-mingw32-windres)

# Libraries and headers of the target only; programs (cmake, ninja) of the build machine.
set(CMAKE_FIND_ROOT_PATH /usr/x86_64-w64-mingw32)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

set(CMAKE_EXE_LINKER_FLAGS_INIT "-static")

# Debian has no mingw builds of the header-only libraries: the top-level CMakeLists.txt takes
# glm, nlohmann-json, CLI11, Catch2 v2 and tinyobjloader from the build machine's headers
# through a folder of links to just those (cmake/FluidHostHeaders.cmake), never all of it.
set(FLUID_HOST_HEADERS /usr/include CACHE PATH "Where the build machine's header-only libraries are")

# FindOpenMP would pick libgomp.dll.a (the DLL's import library) even with -static: name the
# static archive, so that no libgomp-1.dll is needed either.
execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libgomp.a OUTPUT_VARIABLE _fluid_gomp
                OUTPUT_STRIP_TRAILING_WHITESPACE)
if(EXISTS "${_fluid_gomp}")
  set(OpenMP_gomp_LIBRARY "${_fluid_gomp}" CACHE FILEPATH "The static libgomp of mingw-w64")
endif()
