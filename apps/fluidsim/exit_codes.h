// exit_codes.h - fluidsim's exit codes (README): every command's body runs through
// with_exit_codes, which prints what went wrong and maps it to 1 (invalid scene), 3 (no usable
// device, or a scene too large for it), 6 (a run that cannot be resumed) or 4 (anything else).
#pragma once

#include "fluid/backend.h"
#include "fluid/checkpoint.h"
#include "fluid/scene.h"

#include <cstdio>
#include <exception>

namespace fluid {

inline constexpr int kExitInvalidScene = 1;
inline constexpr int kExitNoDevice = 3;
inline constexpr int kExitFailure = 4;
inline constexpr int kExitCannotResume = 6;  // --resume: no checkpoint, a corrupt or foreign one

// `newline`: start the message on a line of its own (after a progress bar).
template <class Body>
int with_exit_codes(Body&& body, bool newline = false) {
  const char* nl = newline ? "\n" : "";
  try {
    return body();
  } catch (const SceneError& e) {
    std::fprintf(stderr, "%sfluidsim: invalid scene: %s\n", nl, e.what());
    return kExitInvalidScene;
  } catch (const DeviceError& e) {
    std::fprintf(stderr, "%sfluidsim: %s\n", nl, e.what());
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
