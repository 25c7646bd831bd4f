# Evaluation: metrics (eval.cc) and the ablation protocols (ablate.cc).
wc_component(eval SOURCES eval.cc ablate.cc DEPS wc_model wc_data wc_geometry nlohmann_json::nlohmann_json)
wc_test(eval_test SOURCES eval_test.cc DEPS wc_eval)
