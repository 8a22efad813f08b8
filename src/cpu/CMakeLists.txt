add_library(volren_cpu SHARED raycaster.cpp raycaster_data.cpp preclassification.cpp macrocells.cpp)
add_library(volren::cpu ALIAS volren_cpu)
set_target_properties(volren_cpu PROPERTIES OUTPUT_NAME volren_cpu EXPORT_NAME cpu)
target_link_libraries(volren_cpu PUBLIC volren::core PRIVATE volren_warnings TBB::tbb)
install(TARGETS volren_cpu EXPORT volrenTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
