# pipeline: the main job in one call (RunVideo): one pass over a video's
# frames for the hands, the visual track and the keyframes to anchor it, then
# the hand model, the anchoring and the fusion.
wc_component(pipeline SOURCES pipeline.cc DEPS wc_label wc_model wc_motion wc_vision)

# The fused case tracks the hands of a real clip three times: slow under the
# sanitizers.
wc_test(pipeline_test SOURCES pipeline_test.cc DEPS wc_pipeline wc_eval
  LABELS real-data SLOW_CASES "^RunVideo[.]FusedOffline" PROPERTIES TIMEOUT 300)
