// vk_util.h - a Vulkan backend for tests, with the Khronos validation layer on. Every test that
// makes one checks at its end that the layer printed nothing.
#pragma once

#include "fluid/vulkan_backend.h"

#include <catch2/catch.hpp>

#include <memory>

namespace fluid::test {

inline std::unique_ptr<VulkanBackend> validated_vulkan(const Plan& plan) {
  VulkanOptions o;
  o.validation = true;
  return std::make_unique<VulkanBackend>(plan, o);
}

inline void require_no_validation_messages(const VulkanBackend& vk) {
  const auto messages = vk.validation_messages();
  for (const auto& m : messages) UNSCOPED_INFO(m);
  REQUIRE(messages.empty());
}

}  // namespace fluid::test
