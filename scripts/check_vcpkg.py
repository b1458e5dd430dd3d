#!/usr/bin/env python3
"""check_vcpkg.py: the Windows build's vcpkg manifest against what the CMake files ask for.

vcpkg.json pins the ports by its builtin-baseline, a vcpkg commit; cmake/vcpkg_baseline.json
records the versions of the ports at that commit (read from a clone of microsoft/vcpkg, which
this machine cannot reach). Checked, each failure named (exit 1):
  - the record is of vcpkg.json's builtin-baseline;
  - every port the manifest names, its features' included, is in the record, with each feature
    it asks for, and every version override is one the record lists;
  - every find_package(NAME MIN ...) of the CMake files whose package comes from a vcpkg port
    asks for at most the baseline's version of that port.
"""
import json
import os
import re
import sys

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
manifest = json.load(open(os.path.join(root, "vcpkg.json")))
record = json.load(open(os.path.join(root, "cmake", "vcpkg_baseline.json")))
# CMake package name -> vcpkg port
PORT_OF = {"nlohmann_json": "nlohmann-json", "glm": "glm", "CLI11": "cli11", "Catch2": "catch2", "PNG": "libpng",
           "tinyobjloader": "tinyobjloader", "Vulkan": "vulkan-headers", "VulkanHeaders": "vulkan-headers",
           "volk": "volk", "glslang": "glslang", "SPIRV-Tools": "spirv-tools", "glfw3": "glfw3"}
errors = []


def version(v):
    return tuple(int(x) for x in re.findall(r"\d+", v))


if manifest.get("builtin-baseline") != record["commit"]:
    errors.append(f"vcpkg.json's builtin-baseline {manifest.get('builtin-baseline')} is not the recorded "
                  f"{record['commit']} (cmake/vcpkg_baseline.json): record the new baseline's versions")
deps = list(manifest.get("dependencies", []))
for feature in manifest.get("features", {}).values():
    deps += feature.get("dependencies", [])
for d in deps:
    name = d if isinstance(d, str) else d["name"]
    if name not in record["ports"]:
        errors.append(f"vcpkg.json names the port '{name}', which the baseline {record['commit'][:12]} does not have")
        continue
    for f in ([] if isinstance(d, str) else d.get("features", [])):
        if f not in record.get("features", {}).get(name, []):
            errors.append(f"vcpkg.json asks for the feature '{f}' of '{name}', which the baseline's port lacks")
for o in manifest.get("overrides", []):
    if o["version"] not in record.get("versions", {}).get(o["name"], []):
        errors.append(f"vcpkg.json overrides '{o['name']}' to {o['version']}, a version the record does not list")
asked = 0
for dirpath, dirnames, filenames in os.walk(root):
    dirnames[:] = [d for d in dirnames if not d.startswith(("build", ".")) and d != "out"]
    for f in filenames:
        if f != "CMakeLists.txt" and not f.endswith(".cmake"):
            continue
        path = os.path.join(dirpath, f)
        for m in re.finditer(r"find_package\(\s*([A-Za-z0-9_-]+)\s+([0-9][0-9.]*)", open(path).read()):
            name, minimum = m.group(1), m.group(2)
            port = PORT_OF.get(name)
            if port is None:
                continue
            asked += 1
            have = record["ports"].get(port)
            if have is None or version(have) < version(minimum):
                errors.append(f"{os.path.relpath(path, root)}: find_package({name} {minimum}) but the baseline's "
                              f"{port} is {have}")
for e in errors:
    print("check_vcpkg: " + e, file=sys.stderr)
if errors:
    sys.exit(1)
print(f"check_vcpkg: vcpkg.json's baseline {record['commit'][:12]} ({record['date']}) has every port and feature "
      f"it names, and meets the {asked} minimum versions of the CMake files")
