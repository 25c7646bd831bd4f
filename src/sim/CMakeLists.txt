wc_component(sim SOURCES activities.cc body.cc detector.cc motion.cc script.cc simulate.cc
             DEPS wc_data wc_geometry)
wc_test(sim_test SOURCES sim_test.cc DEPS wc_sim SLOW_CASES "^Simulate[.]ConstantBaselineMatchesTheRealDatasets$")
