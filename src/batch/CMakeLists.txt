# batch: plans of video archives for Slurm job arrays, the resumable task
# each array element runs, status and merge (see wristcompass/batch.h).
wc_component(batch SOURCES plan.cc records.cc task.cc merge.cc
  DEPS wc_vision wc_data wc_version nlohmann_json::nlohmann_json)
