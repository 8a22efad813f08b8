# Packaging: install volren into a scratch prefix, then configure, build and run a downstream project that finds it
# with find_package(volren) and renders with it.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(downstream_build ${CMAKE_CURRENT_BINARY_DIR}/downstream)
add_test(NAME package.install COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${prefix})
add_test(NAME package.configure_downstream
         COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/downstream -B ${downstream_build} -G Ninja
                 -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
add_test(NAME package.build_downstream COMMAND ${CMAKE_COMMAND} --build ${downstream_build})
add_test(NAME package.run_downstream COMMAND ${downstream_build}/render_sphere ${CMAKE_CURRENT_BINARY_DIR}/sphere.png)
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP volren_installed RESOURCE_LOCK package)
set_tests_properties(package.configure_downstream PROPERTIES FIXTURES_REQUIRED volren_installed
                     FIXTURES_SETUP downstream_configured RESOURCE_LOCK package)
set_tests_properties(package.build_downstream PROPERTIES FIXTURES_REQUIRED downstream_configured
                     FIXTURES_SETUP downstream_built RESOURCE_LOCK package TIMEOUT 300)
set_tests_properties(package.run_downstream PROPERTIES FIXTURES_REQUIRED downstream_built
                     PASS_REGULAR_EXPRESSION "rendered 64x64, [1-9][0-9]* rays")
