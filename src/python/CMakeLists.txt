# The Python module: build/python/granseg (the package: __init__.py and the compiled
# _granseg), importable with PYTHONPATH=build/python; `cmake --install` puts it in the
# interpreter's site-packages.
pybind11_add_module(_granseg NO_EXTRAS granseg_module.cpp)
target_link_libraries(_granseg PRIVATE granseg_lib)
set(GRANSEG_PYTHON_PACKAGE ${CMAKE_BINARY_DIR}/python/granseg)
set_target_properties(_granseg PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${GRANSEG_PYTHON_PACKAGE})
add_custom_command(OUTPUT ${GRANSEG_PYTHON_PACKAGE}/__init__.py
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_SOURCE_DIR}/python/granseg/__init__.py
                           ${GRANSEG_PYTHON_PACKAGE}/__init__.py
                   DEPENDS ${CMAKE_SOURCE_DIR}/python/granseg/__init__.py
                   COMMENT "granseg Python package in ${GRANSEG_PYTHON_PACKAGE}")
add_custom_target(granseg_python_package ALL DEPENDS ${GRANSEG_PYTHON_PACKAGE}/__init__.py)
add_dependencies(_granseg granseg_python_package)
install(TARGETS _granseg LIBRARY DESTINATION ${Python3_SITEARCH}/granseg)
install(FILES ${CMAKE_SOURCE_DIR}/python/granseg/__init__.py DESTINATION ${Python3_SITEARCH}/granseg)
