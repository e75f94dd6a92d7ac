# `import ident`: the module is built beside the libraries (PIC for that)
# and installed into the prefix's Python path.
# NO_EXTRAS: no LTO, which would make the link the slowest step.
pybind11_add_module(ident_python NO_EXTRAS ident_module.cc)
set_target_properties(ident_python PROPERTIES OUTPUT_NAME ident)
target_compile_options(ident_python PRIVATE ${IDENT_WARNINGS})
target_link_libraries(ident_python PRIVATE reports)
install(TARGETS ident_python
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)
