if(NOT TARGET Catch2::Catch2)  # (a cross build defines it: cmake/FluidHostHeaders.cmake)
  find_package(Catch2 REQUIRED)
endif()
# support/: Catch2's main and the helpers the test executables share; each group's own helpers
# (vulkan/vk_util.h, d3d11/dxbc_util.h) sit beside its tests.
add_library(fluid_test_support INTERFACE)
target_sources(fluid_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support/test_main.cpp)
target_include_directories(fluid_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(fluid_test_support INTERFACE Catch2::Catch2)

if(FLUID_BUILD_D3D11)
  # Direct3D 11 against the CPU reference: every pass, a short run, the surface, device errors.
  # Runs on the WARP device unless FLUID_D3D11_DEVICE=hardware.
  # The stand-in shaders of its error tests, compiled at build time as shaders_hlsl/ is.
  include(${CMAKE_SOURCE_DIR}/cmake/FluidDxbc.cmake)
  fluid_embed_dxbc(TARGET fluid_test_dxbc FUNCTION test_dxbc DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/d3d11/hlsl
                   SOURCES wrong_register.hlsl wrong_stride.hlsl wrong_group.hlsl uav_slots.hlsl atomic_count.hlsl
                   INCLUDES ${CMAKE_SOURCE_DIR}/shaders_hlsl ${CMAKE_SOURCE_DIR}/core/include ${FLUID_GENERATED_INCLUDE})
  add_executable(fluid_tests_d3d11 d3d11/test_d3d11.cpp d3d11/test_d3d11_platform.cpp d3d11/test_d3d11_host.cpp)
  target_link_libraries(fluid_tests_d3d11 PRIVATE fluid_core fluid_d3d11 fluid_test_dxbc fluid_test_support d3d11)
  target_compile_definitions(fluid_tests_d3d11 PRIVATE NOMINMAX WIN32_LEAN_AND_MEAN)
  fluid_warnings(fluid_tests_d3d11)
endif()
if(CMAKE_CROSSCOMPILING)
  return()  # the cross build (scripts/cross_build_windows.sh) compiles the D3D11 tests; they run under Wine or on Windows
endif()
include(Catch)
if(FLUID_BUILD_D3D11)
  catch_discover_tests(fluid_tests_d3d11 TEST_PREFIX "d3d11: ")
endif()

# CPU-only tests: scenes, outputs, kernels, the reference.
add_executable(fluid_tests_core core/test_scene.cpp core/test_outputs.cpp core/test_kernels.cpp core/test_cpu.cpp
               core/test_boundary.cpp core/test_terrain.cpp core/test_terrain_fields.cpp core/test_surface.cpp
               core/test_picture.cpp core/test_dfsph.cpp)
target_link_libraries(fluid_tests_core PRIVATE fluid_core fluid_test_support nlohmann_json::nlohmann_json PNG::PNG)
target_compile_definitions(fluid_tests_core PRIVATE FLUID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fluid_warnings(fluid_tests_core)
catch_discover_tests(fluid_tests_core TEST_PREFIX "core: ")

if(FLUID_BUILD_VULKAN)
  # Tests that run both backends; the Khronos validation layer is on in every Vulkan backend here.
  add_executable(fluid_tests_vulkan vulkan/test_grid.cpp vulkan/test_vulkan.cpp vulkan/test_physics.cpp
                 vulkan/test_runner.cpp vulkan/test_collision.cpp vulkan/test_scenes.cpp vulkan/test_height_render.cpp
                 vulkan/test_surface_gpu.cpp vulkan/test_shaders.cpp vulkan/test_render.cpp vulkan/test_camera.cpp vulkan/test_extremes.cpp
                 vulkan/test_host_device.cpp)
  # (fluid_vulkan_internal: test_extremes reads the device's limits as the backend does)
  target_link_libraries(fluid_tests_vulkan PRIVATE fluid_core fluid_vulkan fluid_render_vulkan fluid_simulation fluid_vulkan_internal fluid_spirv
                        fluid_test_support)
  target_compile_definitions(fluid_tests_vulkan PRIVATE FLUID_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             FLUID_TEST_OUTPUT_DIR="${CMAKE_BINARY_DIR}/test-out/render")
  fluid_warnings(fluid_tests_vulkan)
  catch_discover_tests(fluid_tests_vulkan TEST_PREFIX "vulkan: ")
endif()

# The measuring machinery of fluidsim accuracy and validate (measure/validation.h), CPU runs only.
add_executable(fluid_tests_validation measure/test_validation.cpp)
target_link_libraries(fluid_tests_validation PRIVATE fluid_measure fluid_test_support)
target_compile_definitions(fluid_tests_validation PRIVATE FLUID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fluid_warnings(fluid_tests_validation)
catch_discover_tests(fluid_tests_validation TEST_PREFIX "validation: ")

# fluid::Simulation: one terrain for every backend, its errors, stepping as the runner does;
# checkpoints and resumed runs, the atomic writes, the ParaView files (test_checkpoint.cpp).
add_subdirectory(fuzz)  # the fuzz targets' bodies; with FLUID_FUZZ the libFuzzer executables
add_executable(fluid_tests_simulation simulation/test_simulation.cpp simulation/test_checkpoint.cpp
               simulation/test_fuzz_replay.cpp)
target_link_libraries(fluid_tests_simulation PRIVATE fluid_simulation fluid_fuzz_inputs fluid_test_support)
target_compile_definitions(fluid_tests_simulation PRIVATE FLUID_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fluid_warnings(fluid_tests_simulation)
catch_discover_tests(fluid_tests_simulation TEST_PREFIX "simulation: ")

# The build tool that reads the shaders' bindings (tools/shader_bindings): a shader that agrees
# with the resource table gives its entry; one that declares another kind, a slot of no resource,
# or UAV registers out of slot order stops it, naming the shader and the slot.
if(TARGET fluid_shader_bindings)
  set(_bindings_check -DGLSLANG=${GLSLANG_VALIDATOR} -DTOOL=$<TARGET_FILE:fluid_shader_bindings>
      "-DINCLUDES=${CMAKE_SOURCE_DIR}/shaders_hlsl,${CMAKE_SOURCE_DIR}/core/include,${FLUID_GENERATED_INCLUDE}"
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/test-out/bindings -DSTEM=density -DID=Density)
  foreach(t IN ITEMS "agrees|0|^|a shader that agrees with the resource table gives its bindings"
                     "wrong_kind|1|shader 'density' .*slot 8: resource 'density' is a typed buffer .*the shader declares a structured buffer|a shader that declares a typed buffer as structured stops the build"
                     "no_resource|1|shader 'density' .*slot 60: no resource or role|a shader's slot of no resource stops the build"
                     "uav_order|1|shader 'density' .*slot 3: Direct3D 11 UAV register u1|UAV registers out of slot order stop the build")
    string(REPLACE "|" ";" f "${t}")
    list(GET f 0 src)
    list(GET f 1 code)
    list(GET f 2 want)
    list(GET f 3 what)
    add_test(NAME "tools: ${what}"
             COMMAND ${CMAKE_COMMAND} ${_bindings_check} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/tools/${src}.hlsl
                     -DWANT_CODE=${code} "-DWANT=${want}" -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/shader_bindings_check.cmake)
  endforeach()
endif()

# The apps end to end: the default command and the error paths, each checked for its exit code
# and its message.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/apps/expect_exit.sh)
add_test(NAME "app: fluidsim runs a short dam break on the CPU"
         COMMAND ${EXPECT} 0 "dam_break: cpu .* 5 steps" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend cpu --steps 5 --out ${CMAKE_BINARY_DIR}/test-out/cpu)
add_test(NAME "app: fluidsim rejects a missing scene file"
         COMMAND ${EXPECT} 1 "invalid scene: .*no_such_scene.json" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_SOURCE_DIR}/scenes/no_such_scene.json --backend cpu)
add_test(NAME "app: fluidsim rejects a malformed scene"
         COMMAND ${EXPECT} 1 "invalid scene: .*fluid.spacing" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_spacing.json --backend cpu)
add_test(NAME "app: fluidsim stops a blow-up with a message and keeps its outputs"
         COMMAND ${EXPECT} 4 "blew up at step [0-9]+ .*: particle [0-9]+ at \\(.*\\) has speed" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/blow_up.json --backend cpu --out ${CMAKE_BINARY_DIR}/test-out/blowup)
add_test(NAME "app: fluidsim warns about an emitter rate off the stream's rest density, naming the rate that fits"
         COMMAND ${EXPECT} 0 "warning: emitters\\[0\\]\\.rate = 400 particles/s makes its stream 14% denser than rho_0 .*; 350 fits"
                 $<TARGET_FILE:fluidsim> run ${CMAKE_CURRENT_SOURCE_DIR}/data/resume_small.json --backend cpu --steps 2
                 --out ${CMAKE_BINARY_DIR}/test-out/emitter_rate_warn)
add_test(NAME "app: fluidsim warns about a fixed time.dt above the adaptive bound"
         COMMAND ${EXPECT} 4 "warning: time.dt = 0.01 s is above the adaptive step's bound 5.06e-07 s at t = 0 \\(set by the CFL"
                 $<TARGET_FILE:fluidsim> run ${CMAKE_CURRENT_SOURCE_DIR}/data/blow_up.json --backend cpu
                 --out ${CMAKE_BINARY_DIR}/test-out/blowup_warn)
# (the picture only with gnuplot installed: else the command says it was skipped)
find_program(GNUPLOT gnuplot)
if(GNUPLOT)
  set(stability_files "stability.md, stability.png")
else()
  set(stability_files "stability.md \\(no picture\\)")
endif()
add_test(NAME "app: fluidsim stability maps a small scene on the CPU"
         COMMAND ${EXPECT} 0 "blow_up stability: 3 of 4 runs stable \\(2 k x 2 factors\\) on cpu.*${stability_files}"
                 $<TARGET_FILE:fluidsim> stability ${CMAKE_CURRENT_SOURCE_DIR}/data/blow_up.json --backend cpu
                 --k-values 100,1e4 --factors 0.5,50 --max-steps 100 --out ${CMAKE_BINARY_DIR}/test-out/stability)
add_test(NAME "app: fluidsim stability maps a DFSPH scene over density tolerance and CFL factor"
         COMMAND ${EXPECT} 0 "stability_dfsph stability: 4 of 4 runs stable \\(2 density tolerances x 2 CFL factors\\) on cpu.*${stability_files}"
                 $<TARGET_FILE:fluidsim> stability ${CMAKE_CURRENT_SOURCE_DIR}/data/stability_dfsph.json --backend cpu
                 --density-errors 5e-4,1e-2 --cfl-values 0.5,1 --time 0.05 --out ${CMAKE_BINARY_DIR}/test-out/stability_dfsph)
add_test(NAME "app: fluidsim stability refuses WCSPH's axes for a DFSPH scene"
         COMMAND ${EXPECT} 1 "a DFSPH scene has no stiffness and an adaptive step: map it over --density-errors and --cfl-values"
                 $<TARGET_FILE:fluidsim> stability ${CMAKE_CURRENT_SOURCE_DIR}/data/stability_dfsph.json --backend cpu
                 --k-values 100 --out ${CMAKE_BINARY_DIR}/test-out/stability_dfsph_refused)
# --set overrides a scene field for one run: the default dam break at twice the spacing (2,400
# particles, not 20,000).
add_test(NAME "app: fluidsim run --set overrides a scene field for the run"
         COMMAND ${EXPECT} 0 "2400 particles"
                 $<TARGET_FILE:fluidsim> run ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend cpu --steps 1
                 --set fluid.spacing=0.04 --set output.surface=false --out ${CMAKE_BINARY_DIR}/test-out/set_spacing)
add_test(NAME "app: fluidsim --set with a value out of range exits 1 naming the field"
         COMMAND ${EXPECT} 1 "fluid.spacing: value -1 is out of range"
                 $<TARGET_FILE:fluidsim> plan ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --set fluid.spacing=-1)
# A run that would write 91 GB of particle files says so before its first step.
add_test(NAME "app: fluidsim states a large run's cost before its first step"
         COMMAND ${EXPECT} 0 "a large run: 20000 particles, .* MiB of device memory, the CPU reference about .* GiB of host memory; 2 MB of particle files an output \\(PLY and VTP\\), 60001 outputs to t = 60 s, 91\\.20 GB in all; at least [0-9]+ steps"
                 $<TARGET_FILE:fluidsim> run ${CMAKE_CURRENT_SOURCE_DIR}/data/many_outputs.json --backend cpu --steps 1
                 --out ${CMAKE_BINARY_DIR}/test-out/many_outputs)
# The still tank on WCSPH cut off at 0.3 s, its kinetic energy near its peak (2.6e-4 of the
# potential energy; 2.5e-5 at 0.04 s): validate prints its targets with a verdict each and
# exits 7 for the missed one.
add_test(NAME "app: fluidsim validate prints each target's verdict and exits 7 when one is missed"
         COMMAND ${EXPECT} 7 "kinetic energy at the end.*\\(ke_over_pe: at most 0\\.0001\\)  FAIL"
                 $<TARGET_FILE:fluidsim> validate ${CMAKE_SOURCE_DIR}/scenes/validation/still_tank.json --backend cpu
                 --time 0.3 --out ${CMAKE_BINARY_DIR}/test-out/validate_missed)
add_test(NAME "app: fluidsim rejects an unknown backend, exit 2 naming the option and what is allowed"
         COMMAND ${EXPECT} 2 "--backend: d3d12 not in \\{cpu" $<TARGET_FILE:fluidsim> run ${CMAKE_SOURCE_DIR}/scenes/dam_break.json
                 --backend d3d12)
if(FLUID_BUILD_VULKAN)
  # No Vulkan driver at all (the loader finds no ICD): a clear error, not a crash.
  add_test(NAME "app: fluidsim without a Vulkan device says what to do"
           COMMAND ${EXPECT} 3 "mesa-vulkan-drivers.*CPU reference backend" $<TARGET_FILE:fluidsim> run
                   ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend vulkan --steps 1
                   --out ${CMAKE_BINARY_DIR}/test-out/novk)
  set_tests_properties("app: fluidsim without a Vulkan device says what to do" PROPERTIES
                       ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json")
  add_test(NAME "app: fluidsim runs a short dam break on Vulkan with validation"
           COMMAND ${EXPECT} 0 "dam_break: vulkan .* 5 steps" $<TARGET_FILE:fluidsim> run
                   ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend vulkan --steps 5 --validation
                   --out ${CMAKE_BINARY_DIR}/test-out/vulkan)
  set_tests_properties("app: fluidsim runs a short dam break on Vulkan with validation" PROPERTIES
                       FAIL_REGULAR_EXPRESSION "\\[validation")
  # fluidsim compare: a vulkan run agrees with cpu; other physics (less gravity) does not;
  # runs of different lengths cannot be compared. (.ci/run compares d3d11 the same way.)
  add_test(NAME "app: fluidsim compare tells agreeing backends from other physics"
           COMMAND ${CMAKE_COMMAND} -DFLUIDSIM=$<TARGET_FILE:fluidsim>
                   -DSCENE=${CMAKE_SOURCE_DIR}/scenes/validation/backend_compare.json
                   -DOTHER_SCENE=${CMAKE_CURRENT_SOURCE_DIR}/data/backend_compare_other.json
                   -DOUT=${CMAKE_BINARY_DIR}/test-out/compare -DBACKEND=vulkan
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/compare_runs.cmake)
  # Reproducible runs: the CPU reference gives the same bytes with 1 and 2 threads, Vulkan the
  # same bytes run after run (grid_order: the order within a cell is the ids', not the atomics').
  add_test(NAME "app: runs are bit-identical: the CPU at 1 and 2 threads, Vulkan run after run"
           COMMAND ${CMAKE_COMMAND} -DFLUIDSIM=$<TARGET_FILE:fluidsim>
                   -DSCENE=${CMAKE_SOURCE_DIR}/scenes/validation/backend_compare.json
                   -DOUT=${CMAKE_BINARY_DIR}/test-out/reproducible -DBACKENDS=cpu,vulkan
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/reproducible_runs.cmake)
endif()
# Checkpoints and resume (docs/usage.md, "Resuming a run"): a run stopped by --steps or --time or
# killed with SIGKILL at five moments, then resumed, writes byte for byte an uninterrupted run's
# outputs; what a killed run leaves is complete (check_outputs.py: every PLY, OBJ, VTP, .pvd and
# stats.csv row; with python3-vtk9 installed VTK's own reader opens every .vtp too); --resume's
# errors. Needs python3 and coreutils' timeout and truncate.
find_program(FLUID_PYTHON3 NAMES python3)
if(FLUID_PYTHON3)
  # A Python script of tests/apps/ that prints PASS when all its checks hold: fluidsim, the
  # small resume scene and a work folder test-out/<work> as its arguments.
  function(fluid_script_test name script work)
    add_test(NAME "${name}" COMMAND ${FLUID_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/apps/${script} $<TARGET_FILE:fluidsim>
                                    ${CMAKE_CURRENT_SOURCE_DIR}/data/resume_small.json ${CMAKE_BINARY_DIR}/test-out/${work})
    set_tests_properties("${name}" PROPERTIES PASS_REGULAR_EXPRESSION "PASS")
  endfunction()
  fluid_script_test("app: SIGTERM and SIGINT stop a run with its files complete, saying how to resume, and it resumes"
                    signal_stop.py signal_stop)
  if(FLUID_BUILD_VULKAN)
    fluid_script_test(
      "app: a Vulkan device lost mid-run keeps the outputs to its checkpoint, says how to resume, and resumes"
      device_lost.py device_lost)
  endif()
endif()
find_program(FLUID_TIMEOUT NAMES timeout)
find_program(FLUID_TRUNCATE NAMES truncate)
if(FLUID_PYTHON3 AND FLUID_TIMEOUT AND FLUID_TRUNCATE)
  add_test(NAME "app: resume: a stopped or SIGKILLed run resumed writes an uninterrupted run's bytes"
           COMMAND ${CMAKE_COMMAND} -DFLUIDSIM=$<TARGET_FILE:fluidsim>
                   -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/data/resume_small.json
                   -DOTHER_SCENE=${CMAKE_CURRENT_SOURCE_DIR}/data/resume_small_stiffer.json
                   -DFOREIGN_SCENE=${CMAKE_SOURCE_DIR}/scenes/validation/backend_compare.json
                   -DOUT=${CMAKE_BINARY_DIR}/test-out/resume -DPYTHON=${FLUID_PYTHON3} -DTIMEOUT=${FLUID_TIMEOUT}
                   -DTRUNCATE=${FLUID_TRUNCATE} -DCHECKER=${CMAKE_CURRENT_SOURCE_DIR}/apps/check_outputs.py
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/resume_runs.cmake)
else()
  message(STATUS "python3, timeout or truncate not found: the resume test is left out")
endif()
add_test(NAME "app: resume: --resume refuses --out"
         COMMAND ${EXPECT} 2 "--out excludes --resume" $<TARGET_FILE:fluidsim> run
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/resume_small.json --backend cpu --resume ${CMAKE_BINARY_DIR}/test-out
                 --out ${CMAKE_BINARY_DIR}/test-out/elsewhere)
if(FLUID_BUILD_VULKAN)
  # A CPU run's checkpoint is not resumed on Vulkan (its outputs so far are the CPU's).
  add_test(NAME "app: resume: --resume refuses another backend's run"
           COMMAND ${EXPECT} 6 "written by the cpu backend, this run's is vulkan \\(resume it with --backend cpu\\)"
                   $<TARGET_FILE:fluidsim> run ${CMAKE_CURRENT_SOURCE_DIR}/data/resume_small.json --backend vulkan
                   --resume ${CMAKE_BINARY_DIR}/test-out/resume/steps_stopped)
  set_tests_properties("app: resume: --resume refuses another backend's run" PROPERTIES
                       DEPENDS "app: resume: a stopped or SIGKILLed run resumed writes an uninterrupted run's bytes")
  # Vulkan resumes its own runs: stopped at step 123 and resumed, the later outputs are there, in
  # order, with the same steps and times as an uninterrupted Vulkan run's (and, a run being
  # bit-reproducible on one device, the same bytes).
  add_test(NAME "app: resume: a Vulkan run stopped and resumed writes an uninterrupted run's outputs"
           COMMAND ${CMAKE_COMMAND} -DFLUIDSIM=$<TARGET_FILE:fluidsim>
                   -DSCENE=${CMAKE_CURRENT_SOURCE_DIR}/data/resume_small.json -DOUT=${CMAKE_BINARY_DIR}/test-out/resume_vulkan
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/resume_vulkan.cmake)
endif()

# What the plan holds: the terrain pass and its variants only where the scene has a terrain,
# which samples the maps (s) as textures through their sampler.
# Device memory per particle: particles and sorted 32 B each, cell_of, rank, density, pressure
# 4 B each, accel 16 B, the neighbour masks 9 rows x 8 B in 5 texels of 16 B and their count 4 B
# (dam_break: no tension).
add_test(NAME "app: fluidsim plan prints the device memory per particle"
         COMMAND ${EXPECT} 0 "device memory per particle: 180 B in the per-particle buffers; 827.1 B with the grid"
                 $<TARGET_FILE:fluidsim> plan ${CMAKE_SOURCE_DIR}/scenes/dam_break.json)
add_test(NAME "app: fluidsim plan lists the terrain pass for road_spill"
         COMMAND ${EXPECT} 0 "terrain_collision.*particles:rw/u0.*heights:s/t12 normals:s/t13 terrain_sampler:s/s0" $<TARGET_FILE:fluidsim> plan
                 ${CMAKE_SOURCE_DIR}/scenes/road_spill.json)
add_test(NAME "app: fluidsim plan lists road_spill's maps as textures with their size and format"
         COMMAND ${EXPECT} 0 "normals +texture 2D 256x128 R32G32B32A32_FLOAT, 16 B a texel = +524288 B"
                 $<TARGET_FILE:fluidsim> plan ${CMAKE_SOURCE_DIR}/scenes/road_spill.json)
add_test(NAME "app: fluidsim plan leaves the terrain out of the dam break"
         COMMAND ${EXPECT} 0 "total device memory" $<TARGET_FILE:fluidsim> plan ${CMAKE_SOURCE_DIR}/scenes/dam_break.json)
set_tests_properties("app: fluidsim plan leaves the terrain out of the dam break" PROPERTIES
                     FAIL_REGULAR_EXPRESSION "terrain|heights|texture|sampler")
add_test(NAME "app: fluidsim plan names the dam break's pressure force and particle mass"
         COMMAND ${EXPECT} 0 "pressure force: conservative \\(cubic spline density.*particle mass 0.008 kg"
                 $<TARGET_FILE:fluidsim> plan ${CMAKE_SOURCE_DIR}/scenes/dam_break.json)
# The surface passes only where the scene writes surfaces.
add_test(NAME "app: fluidsim plan lists the surface passes of the dam break"
         COMMAND ${EXPECT} 0 "surface_generate .*vertices:rw" $<TARGET_FILE:fluidsim> plan
                 ${CMAKE_SOURCE_DIR}/scenes/dam_break.json)
add_test(NAME "app: fluidsim plan gives a liquid without viscosity the forces without the term"
         COMMAND ${EXPECT} 0 "forces +shader forces_inviscid" $<TARGET_FILE:fluidsim> plan
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/blow_up.json)
add_test(NAME "app: fluidsim plan leaves the surface out of a scene without surface output"
         COMMAND ${EXPECT} 0 "no surface passes" $<TARGET_FILE:fluidsim> plan ${CMAKE_CURRENT_SOURCE_DIR}/data/blow_up.json)
set_tests_properties("app: fluidsim plan leaves the surface out of a scene without surface output" PROPERTIES
                     FAIL_REGULAR_EXPRESSION "surface_mark|field|bricks")

# Pictures: fluidsim --render and the viewer, each checked for its exit code and for PNGs that
# are not blank (png_check).
if(FLUID_BUILD_VULKAN)
  add_executable(png_check apps/png_check.cpp)
  target_link_libraries(png_check PRIVATE fluid_core)
  fluid_warnings(png_check)
  set(CHECK_PNG ${CMAKE_CURRENT_SOURCE_DIR}/apps/run_and_check_png.cmake)
  set(render_out ${CMAKE_BINARY_DIR}/test-out/render_app)
  add_test(NAME "app: fluidsim --render on the CPU backend writes a picture per output"
           COMMAND ${CMAKE_COMMAND} -DCLEAN=${render_out} -DCHECK=$<TARGET_FILE:png_check> -DSIZE=960|540
                   "-DCMD=$<TARGET_FILE:fluidsim>|run|${CMAKE_SOURCE_DIR}/scenes/dam_break.json|--backend|cpu|--steps|2|--render|--validation|--out|${render_out}"
                   "-DPNGS=${render_out}/frame_00000.png|${render_out}/frame_00001.png" -P ${CHECK_PNG})
  if(FLUID_PYTHON3)
    add_test(NAME "app: fluidsim --render on Vulkan keeps the passes' GPU timings"
             COMMAND ${FLUID_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/apps/render_pass_timings.py $<TARGET_FILE:fluidsim>
                     ${CMAKE_SOURCE_DIR}/scenes/dam_break.json ${CMAKE_BINARY_DIR}/test-out/render_timings)
  endif()
  find_program(FFMPEG ffmpeg)
  find_program(FFPROBE ffprobe)
  if(FFMPEG AND FFPROBE)
    # The animation of the run above's pictures.
    set_tests_properties("app: fluidsim --render on the CPU backend writes a picture per output" PROPERTIES
                         FIXTURES_SETUP render_frames)
    add_test(NAME "app: scripts/animate.sh makes an MP4 and a GIF of a run's pictures"
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/animate_check.sh ${CMAKE_SOURCE_DIR} ${render_out}
                     ${CMAKE_BINARY_DIR}/test-out/animate)
    set_tests_properties("app: scripts/animate.sh makes an MP4 and a GIF of a run's pictures" PROPERTIES
                         FIXTURES_REQUIRED render_frames)
  endif()
  # A scene that writes no mesh: on vulkan the pictures draw the liquid from the backend's buffers.
  set(device_out ${CMAKE_BINARY_DIR}/test-out/render_on_device)
  add_test(NAME "app: fluidsim --render on Vulkan draws the liquid from the backend's buffers"
           COMMAND ${CMAKE_COMMAND} -DCLEAN=${device_out} -DCHECK=$<TARGET_FILE:png_check> -DSIZE=320|180
                   "-DCMD=$<TARGET_FILE:fluidsim>|run|${CMAKE_CURRENT_SOURCE_DIR}/data/render_on_device.json|--backend|vulkan|--steps|2|--render|--validation|--out|${device_out}"
                   "-DPNGS=${device_out}/frame_00000.png|${device_out}/frame_00001.png" -P ${CHECK_PNG})
  set_tests_properties("app: fluidsim --render on Vulkan draws the liquid from the backend's buffers" PROPERTIES
                       FAIL_REGULAR_EXPRESSION "\\[validation")
  add_test(NAME "app: fluidsim --render without a Vulkan device stops before simulating"
           COMMAND ${EXPECT} 3 "pictures need a Vulkan device.*mesa-vulkan-drivers" $<TARGET_FILE:fluidsim> run
                   ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend cpu --steps 2 --render
                   --out ${CMAKE_BINARY_DIR}/test-out/render_novk)
  set_tests_properties("app: fluidsim --render without a Vulkan device stops before simulating" PROPERTIES
                       ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/icd.json;VK_DRIVER_FILES=/nonexistent/icd.json"
                       FAIL_REGULAR_EXPRESSION "dam_break: cpu")
  if(TARGET fluidview)
    find_program(XVFB_RUN xvfb-run)
    if(XVFB_RUN)
      set(view_out ${CMAKE_BINARY_DIR}/test-out/view)
      add_test(NAME "app: fluidview runs 5 frames in a virtual display and writes a screenshot"
               COMMAND ${CMAKE_COMMAND} -DCLEAN=${view_out} -DCHECK=$<TARGET_FILE:png_check> -DSIZE=960|540
                       "-DCMD=${XVFB_RUN}|-a|$<TARGET_FILE:fluidview>|${CMAKE_SOURCE_DIR}/scenes/dam_break.json|--backend|cpu|--frames|5|--screenshot|${view_out}/shot.png|--validation"
                       "-DPNGS=${view_out}/shot.png" -P ${CHECK_PNG})
      # The Vulkan backend beside the viewer's own instance and device (volk's global functions
      # then belong to the backend's instance).
      add_test(NAME "app: fluidview with the Vulkan backend writes a screenshot"
               COMMAND ${CMAKE_COMMAND} -DCLEAN=${view_out}_vulkan -DCHECK=$<TARGET_FILE:png_check> -DSIZE=960|540
                       "-DCMD=${XVFB_RUN}|-a|$<TARGET_FILE:fluidview>|${CMAKE_SOURCE_DIR}/scenes/dam_break.json|--backend|vulkan|--frames|2|--screenshot|${view_out}_vulkan/shot.png|--validation"
                       "-DPNGS=${view_out}_vulkan/shot.png" -P ${CHECK_PNG})
      # The library as an engine uses it: the installed package, examples/ built against it alone,
      # the simulation on the example's own device and drawn from its buffers (docs/library.md).
      add_test(NAME "app: examples/ builds against the installed package and draws the liquid from the simulation's buffers"
               COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSOURCE=${CMAKE_SOURCE_DIR}
                       "-DGENERATOR=${CMAKE_GENERATOR}" -DXVFB=${XVFB_RUN} -DCHECK=$<TARGET_FILE:png_check>
                       -DOUT=${CMAKE_BINARY_DIR}/test-out/package -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/example_package.cmake)
    else()
      message(STATUS "xvfb-run not found: the fluidview screenshot test is left out (Debian package xvfb)")
    endif()
    add_test(NAME "app: fluidview without a display says so"
             COMMAND ${EXPECT} 3 "cannot open a window.*xvfb-run" $<TARGET_FILE:fluidview>
                     ${CMAKE_SOURCE_DIR}/scenes/dam_break.json --backend cpu --frames 1)
    set_tests_properties("app: fluidview without a display says so" PROPERTIES ENVIRONMENT "DISPLAY=;WAYLAND_DISPLAY=")
    add_test(NAME "app: fluidview rejects a malformed scene"
             COMMAND ${EXPECT} 1 "invalid scene: .*fluid.spacing" $<TARGET_FILE:fluidview>
                     ${CMAKE_CURRENT_SOURCE_DIR}/data/bad_spacing.json --backend cpu)
  endif()
endif()
