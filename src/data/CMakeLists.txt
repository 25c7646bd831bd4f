wc_component(data SOURCES atomic_file.cc DEPS wc_geometry)
