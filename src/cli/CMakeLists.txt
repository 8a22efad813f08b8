find_package(CLI11 REQUIRED)
add_executable(volren main.cpp render_command.cpp info_command.cpp generate_command.cpp progress_bar.cpp)
target_link_libraries(volren PRIVATE volren::core volren::cpu volren_warnings CLI11::CLI11 nlohmann_json::nlohmann_json)
install(TARGETS volren RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
