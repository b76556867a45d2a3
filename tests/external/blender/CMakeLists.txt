# External.Blender.*: ctfit's renders against the real Blender 3.4 (Debian's `blender`, Cycles).
# blender_checks.py exits 77 (SKIP) with the reason when blender is absent or not 3.x. It needs
# numpy and OpenImageIO's Python module: Debian's /usr/bin/python3 (scripts/setup installs them).
# Not in sanitizer builds: these check an external renderer's arithmetic, not ctfit's memory.
if(CTFIT_SANITIZE OR CTFIT_FUZZ)
  return()
endif()

set(CTFIT_BLENDER_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with numpy and OpenImageIO for the Blender checks")
set(checks ${CMAKE_CURRENT_SOURCE_DIR}/blender_checks.py)
foreach(pair "LambertScene;lambert" "CookTorranceExports;exports" "PrincipledFormulas;principled")
  list(GET pair 0 name)
  list(GET pair 1 check)
  add_test(NAME External.Blender.${name}
    COMMAND ${CTFIT_BLENDER_PYTHON} ${checks} ${check} --ctfit $<TARGET_FILE:ctfit_cli>
      --source-dir ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/${check})
  set_tests_properties(External.Blender.${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
    LABELS external)
endforeach()
