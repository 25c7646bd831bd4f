wc_component(features SOURCES features.cc DEPS wc_data wc_geometry)
wc_test(features_test SOURCES features_test.cc DEPS wc_features)
