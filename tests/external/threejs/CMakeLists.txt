# ctfit's renders against the real three.js (headless Chromium, SwiftShader
# WebGL2): docs/external-renderers.md. scripts/setup installs chromium and, under
# .tools/, three and puppeteer-core; without them the tests skip (77).
# Not in sanitizer builds: these check an external renderer's arithmetic, not
# ctfit's memory (as tests/external/blender).
if(CTFIT_SANITIZE OR CTFIT_FUZZ)
  return()
endif()
find_program(CTFIT_NODE node)
function(ctfit_threejs_test name mode)
  add_test(NAME External.ThreeJs.${name}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/run_cases.py
                   $<TARGET_FILE:ctfit_cli> ${CMAKE_CURRENT_BINARY_DIR}/${mode} ${mode})
  set_tests_properties(External.ThreeJs.${name} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS external
    ENVIRONMENT "CTFIT_TOOLS_DIR=${PROJECT_SOURCE_DIR}/.tools;CTFIT_NODE=${CTFIT_NODE}")
endfunction()
# The harness itself (no exporter): ctfit's Lambert sphere, and three's shader
# against its transcription (three_model.py).
ctfit_threejs_test(LambertScene scene)
# `ctfit export --to gltf` against its stated mismatch (Cook-Torrance materials, and one of
# the gltf-pbr model, whose export is exact).
ctfit_threejs_test(CookTorranceExports exports)
# ctfit fit --model gltf-pbr on three.js renders of glTF dielectrics (two lights):
# roughness within 5%, baseColorFactor within 2% per channel, light_scale fitted too.
# (fit_three_render.py --known-light holds it at the renders' intensity, 1, where ior
# is then determined: run by hand; CI's time is kept for the test above.)
function(ctfit_threejs_fit_test name)
  add_test(NAME External.ThreeJs.${name}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fit_three_render.py
                   $<TARGET_FILE:ctfit_cli> ${CMAKE_CURRENT_BINARY_DIR}/${name} ${ARGN})
  set_tests_properties(External.ThreeJs.${name} PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS external
    ENVIRONMENT "CTFIT_TOOLS_DIR=${PROJECT_SOURCE_DIR}/.tools;CTFIT_NODE=${CTFIT_NODE}")
endfunction()
ctfit_threejs_fit_test(FitsAThreeJsRender)
