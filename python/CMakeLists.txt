# `import ident`: the module is built beside the libraries (PIC for that)
# and installed where Debian's python3 looks under the prefix
# (/usr/local/lib/python3.11/dist-packages by default).
# NO_EXTRAS: no LTO, which would make the link the slowest step.
pybind11_add_module(ident_python NO_EXTRAS ident_module.cc task_keywords.cc)
set_target_properties(ident_python PROPERTIES OUTPUT_NAME ident)
target_compile_options(ident_python PRIVATE ${IDENT_WARNINGS})
target_link_libraries(ident_python PRIVATE tasks)
install(TARGETS ident_python
        LIBRARY DESTINATION
          lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
