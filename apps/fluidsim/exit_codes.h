// exit_codes.h - fluidsim's exit codes (README): every command's body runs through
// with_exit_codes, which prints what went wrong and maps it to 1 (invalid scene), 3 (no usable
// device, or a scene too large for it), 6 (a run that cannot be resumed) or 4 (anything else);
// a command line that does not parse (an unknown option, a value out of its range) exits 2;
// compare's disagreement is 5 and validate's missed target 7 (their commands return them).
#pragma once

#include "fluid/backend.h"
#include "fluid/checkpoint.h"
#include "fluid/scene.h"

#include <cstdio>
#include <exception>

namespace fluid {

inline constexpr int kExitInvalidScene = 1;
inline constexpr int kExitUsage = 2;  // the command line (CLI11's message names the option)
inline constexpr int kExitNoDevice = 3;
inline constexpr int kExitFailure = 4;
inline constexpr int kExitCannotResume = 6;  // --resume: no checkpoint, a corrupt or foreign one
inline constexpr int kExitTargetMissed = 7;  // validate: a validation's target is missed

// `newline`: start the message on a line of its own (after a progress bar).
template <class Body>
int with_exit_codes(Body&& body, bool newline = false) {
  const char* nl = newline ? "\n" : "";
  try {
    return body();
  } catch (const SceneError& e) {
    std::fprintf(stderr, "%sfluidsim: invalid scene: %s\n", nl, e.what());
    return kExitInvalidScene;
  } catch (const HostMemoryError& e) {  // the CPU reference: the message says what to change
    std::fprintf(stderr, "%sfluidsim: %s\n", nl, e.what());
    return kExitNoDevice;
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "%sfluidsim: %s\n", nl, e.what());
    if (e.unavailable())  // the library's message names the device and the remedy; the options here
      std::fprintf(stderr,
                   "fluidsim: --backend cpu runs the CPU reference, which needs no device; pictures (--render) "
                   "need one on every backend: leave out --render\n");
    return e.unavailable() ? kExitNoDevice : kExitFailure;
  } catch (const CheckpointError& e) {
    std::fprintf(stderr, "%sfluidsim: %s\n", nl, e.what());
    return kExitCannotResume;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%sfluidsim: %s\n", nl, e.what());
    return kExitFailure;
  }
}

}  // namespace fluid
