# Windows: MSVC through the CMake preset "windows" (CMakePresets.json), dependencies from vcpkg in
# manifest mode (vcpkg.json), then the Direct3D 11 tests on the WARP software device: every pass,
# a dam break and the surface against the CPU reference, and the device and shader errors.
name: windows

on:
  push:
  pull_request:

jobs:
  d3d11:
    runs-on: windows-2022
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4

      - name: Use the runner's vcpkg
        shell: pwsh
        run: echo "VCPKG_ROOT=$env:VCPKG_INSTALLATION_ROOT" >> $env:GITHUB_ENV

      - name: Configure (vcpkg installs the dependencies)
        run: cmake --preset windows

      - name: Build
        run: cmake --build --preset windows --parallel

      - name: Test (D3D11 on WARP against the CPU reference)
        run: ctest --preset windows

      - name: fluidsim on D3D11 (WARP)
        shell: pwsh
        run: |
          .\build-windows\apps\Release\fluidsim.exe run scenes\dam_break.json --backend d3d11 --warp --steps 20 --out out\d3d11
          if ($LASTEXITCODE -ne 0) { exit $LASTEXITCODE }
