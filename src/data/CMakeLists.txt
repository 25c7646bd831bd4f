wc_component(data SOURCES atomic_file.cc csv.cc sequence.cc splits.cc DEPS wc_geometry)
wc_test(atomic_file_test SOURCES atomic_file_test.cc DEPS wc_data)
wc_test(csv_test SOURCES csv_test.cc DEPS wc_data)
wc_test(splits_test SOURCES splits_test.cc DEPS wc_data)
