# Each subfolder with a CMakeLists.txt is one component.
sextant_add_component_dirs()
