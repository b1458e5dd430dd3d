// scene_check.h - what reading a scene (scene_read.cpp) and validating one (scene_validate.cpp)
// share: the form of every SceneError message, "<source>: <field>: <what>", and the validation
// of a scene under the name its messages start with (the file read, or the scene's name for one
// built in code). Private to the core.
#pragma once

#include "fluid/scene.h"

#include <string>
#include <utility>

namespace fluid::scene_check {

// Every message starts with the source and the field's JSON path.
class Ctx {
 public:
  explicit Ctx(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw SceneError(source_ + ": " + (field.empty() ? std::string() : field + ": ") + what);
  }

 private:
  std::string source_;
};

// The ranges and consistency of every field of a scene; the first problem is a SceneError.
void validate(const Scene& s, const Ctx& c);

}  // namespace fluid::scene_check
