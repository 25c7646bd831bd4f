# Evaluation: metrics (eval.cc), the ablation protocols (ablate.cc) and the
# transfer protocol on simulated regimes (transfer.cc).
wc_component(eval SOURCES eval.cc ablate.cc transfer.cc DEPS wc_model wc_sim wc_data wc_geometry nlohmann_json::nlohmann_json)
wc_test(eval_test SOURCES eval_test.cc DEPS wc_eval)
