add_library(volren_cpu SHARED raycaster.cpp raycaster_data.cpp preclassification.cpp macrocells.cpp light_volume.cpp
            sampling_pilot.cpp)
add_library(volren::cpu ALIAS volren_cpu)
set_target_properties(volren_cpu PROPERTIES OUTPUT_NAME volren_cpu EXPORT_NAME cpu)
target_link_libraries(volren_cpu PUBLIC volren::core PRIVATE volren_warnings TBB::tbb)
target_include_directories(volren_cpu PRIVATE ${PROJECT_SOURCE_DIR}/src/core)  # parallel.h
if(VOLREN_STD_THREADS)
  target_compile_definitions(volren_cpu PRIVATE VOLREN_STD_THREADS=1)
endif()
install(TARGETS volren_cpu EXPORT volrenTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/volren/cpu DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/volren)
