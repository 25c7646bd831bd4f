# Evaluation: metrics (eval.cc), the ablation protocols (ablate.cc) and the
# transfer protocol on simulated regimes (transfer.cc). metrics needs no model
# (and so no libtorch): the report's figures use it alone.
wc_component(metrics SOURCES eval.cc statistics.cc DEPS wc_data wc_geometry nlohmann_json::nlohmann_json)
wc_component(eval SOURCES ablate.cc transfer.cc DEPS wc_metrics wc_model wc_sim wc_data wc_geometry nlohmann_json::nlohmann_json)
wc_test(eval_test SOURCES eval_test.cc DEPS wc_eval)
wc_test(transfer_test SOURCES transfer_test.cc DEPS wc_eval LABELS slow)
