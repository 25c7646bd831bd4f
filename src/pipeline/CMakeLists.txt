# pipeline: the main job in one call (RunVideo): one pass over a video's
# frames for the hands, the visual track and the keyframes to anchor it, then
# the hand model, the anchoring and the fusion.
wc_component(pipeline SOURCES pipeline.cc DEPS wc_label wc_model wc_motion wc_vision)

wc_test(pipeline_test SOURCES pipeline_test.cc DEPS wc_pipeline wc_eval
  LABELS real-data PROPERTIES TIMEOUT 300)
