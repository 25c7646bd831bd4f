wc_component(geometry SOURCES geometry.cc kalman.cc)
wc_test(geometry_test SOURCES geometry_test.cc DEPS wc_geometry)
wc_test(kalman_test SOURCES kalman_test.cc DEPS wc_geometry)
