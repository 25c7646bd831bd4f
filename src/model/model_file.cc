// The model file. Layout (all integers little-endian):
//   8 bytes  magic "WCMODEL\0"
//   u32      format version (kFormatVersion)
//   u64      header length H
//   H bytes  JSON header: library version, config, feature stats, and per
//            member a tensor table {name, shape, offset (floats), count}
//   u64      payload length P (bytes), then P bytes of float32 tensor data
//   u64      FNV-1a 64-bit checksum of every byte before it
// Loading from PyTorch: see bench/torch_reference.py (load_wristcompass_model).
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "wristcompass/internal/atomic_file.h"
#include "model/model_impl.h"
#include "wristcompass/version.h"

namespace wc {
namespace {

constexpr char kMagic[8] = {'W', 'C', 'M', 'O', 'D', 'E', 'L', '\0'};
constexpr uint32_t kFormatVersion = 1;

uint64_t Fnv1a(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

template <typename T>
void Put(std::string* s, T v) {
  s->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <typename T>
bool Get(const std::string& s, size_t* pos, T* v) {
  if (*pos + sizeof(T) > s.size()) return false;
  std::memcpy(v, s.data() + *pos, sizeof(T));
  *pos += sizeof(T);
  return true;
}

bool ConfigFromJson(const nlohmann::json& j, ModelConfig* c, std::string* error) {
  try {
    if (!ParseArch(j.at("arch").get<std::string>(), &c->arch) ||
        !ParseFeatureKind(j.at("features").get<std::string>(), &c->features.kind) ||
        !ParseTargetMode(j.at("target").get<std::string>(), &c->target)) {
      *error = "unknown arch, features or target in the configuration";
      return false;
    }
    c->features.smooth = j.at("smooth").get<bool>();
    c->features.smoothing.accel_sigma = j.at("smooth_accel_sigma").get<double>();
    c->features.smoothing.measure_sigma = j.at("smooth_measure_sigma").get<double>();
    c->window = j.at("window").get<int>();
    c->hidden = j.at("hidden").get<int>();
    c->layers = j.at("layers").get<int>();
    // Absent in files from before output filtering: off.
    c->output.smoothing_s = j.value("output_smoothing_s", 0.0);
    c->output.gain = j.value("output_gain", 1.0);
    c->fps = j.value("fps", 0.0);  // absent: unknown
  } catch (const std::exception& e) {
    *error = std::string("configuration: ") + e.what();
    return false;
  }
  return c->IsValid(error);
}

}  // namespace

nlohmann::json ConfigJson(const ModelConfig& c) {
  return {{"arch", ArchName(c.arch)},
          {"features", FeatureName(c.features.kind)},
          {"smooth", c.features.smooth},
          {"smooth_accel_sigma", c.features.smoothing.accel_sigma},
          {"smooth_measure_sigma", c.features.smoothing.measure_sigma},
          {"window", c.window},
          {"hidden", c.hidden},
          {"layers", c.layers},
          {"target", TargetModeName(c.target)},
          {"output_smoothing_s", c.output.smoothing_s},
          {"output_gain", c.output.gain},
          {"fps", c.fps}};
}

bool Model::Save(const std::string& path, std::string* error) const {
  const Impl& m = *impl_;
  nlohmann::json header;
  header["format"] = "wristcompass-model";
  header["library_version"] = Version();
  header["config"] = ConfigJson(m.config);
  header["stats"] = {{"mean", m.stats.mean}, {"std", m.stats.std}};
  std::string payload;
  nlohmann::json members = nlohmann::json::array();
  for (const Member& mem : m.members) {
    nlohmann::json tensors = nlohmann::json::array();
    for (const NamedTensor& t : mem.tensors) {
      tensors.push_back({{"name", t.name},
                         {"shape", t.shape},
                         {"offset", payload.size() / sizeof(float)},
                         {"count", t.data.size()}});
      payload.append(reinterpret_cast<const char*>(t.data.data()), t.data.size() * sizeof(float));
    }
    members.push_back({{"tensors", tensors}});
  }
  header["members"] = members;
  const std::string h = header.dump();
  std::string bytes(kMagic, sizeof(kMagic));
  Put<uint32_t>(&bytes, kFormatVersion);
  Put<uint64_t>(&bytes, h.size());
  bytes += h;
  Put<uint64_t>(&bytes, payload.size());
  bytes += payload;
  Put<uint64_t>(&bytes, Fnv1a(bytes));
  return WriteFileAtomic(path, bytes, error);
}

bool Model::Load(const std::string& path, Model* model, std::string* error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open model file";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  auto fail = [&](const std::string& why) {
    *error = path + ": " + why;
    return false;
  };
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    return fail("not a WristCompass model file (bad magic)");
  size_t pos = sizeof(kMagic);
  uint32_t version = 0;
  uint64_t hlen = 0, plen = 0, checksum = 0;
  if (!Get(bytes, &pos, &version)) return fail("truncated model file");
  if (version != kFormatVersion)
    return fail("model file format version " + std::to_string(version) +
                " is not supported (this build reads version " + std::to_string(kFormatVersion) +
                ")");
  if (!Get(bytes, &pos, &hlen) || hlen > bytes.size() - pos)
    return fail("truncated model file (header)");
  const std::string h = bytes.substr(pos, hlen);
  pos += hlen;
  if (!Get(bytes, &pos, &plen) || plen > bytes.size() - pos)
    return fail("truncated model file (weights)");
  const size_t payload_at = pos;
  pos += plen;
  if (!Get(bytes, &pos, &checksum)) return fail("truncated model file (checksum)");
  if (pos != bytes.size()) return fail("trailing bytes after the checksum");
  if (Fnv1a(bytes.substr(0, pos - sizeof(uint64_t))) != checksum)
    return fail("checksum mismatch: the file is corrupt");
  if (plen % sizeof(float) != 0) return fail("weights are not float32");
  Model loaded;
  Impl& m = *loaded.impl_;
  try {
    const nlohmann::json header = nlohmann::json::parse(h);
    if (header.at("format").get<std::string>() != "wristcompass-model")
      return fail("header format is not wristcompass-model");
    std::string why;
    if (!ConfigFromJson(header.at("config"), &m.config, &why)) return fail(why);
    m.stats.mean = header.at("stats").at("mean").get<std::vector<double>>();
    m.stats.std = header.at("stats").at("std").get<std::vector<double>>();
    const size_t nfloats = plen / sizeof(float);
    for (const auto& jm : header.at("members")) {
      Member mem;
      for (const auto& jt : jm.at("tensors")) {
        NamedTensor t;
        t.name = jt.at("name").get<std::string>();
        t.shape = jt.at("shape").get<std::vector<int64_t>>();
        const size_t off = jt.at("offset").get<size_t>();
        const size_t count = jt.at("count").get<size_t>();
        if (off > nfloats || count > nfloats - off || static_cast<int64_t>(count) != t.numel())
          return fail("tensor '" + t.name + "' lies outside the weights or has a wrong size");
        t.data.resize(count);
        std::memcpy(t.data.data(), bytes.data() + payload_at + off * sizeof(float),
                    count * sizeof(float));
        mem.tensors.push_back(std::move(t));
      }
      m.members.push_back(std::move(mem));
    }
  } catch (const std::exception& e) {
    return fail(std::string("malformed header: ") + e.what());
  }
  if (m.members.empty()) return fail("the model has no ensemble member (no weights)");
  std::string why;
  if (!m.Prepare(&why)) return fail(why);
  *model = std::move(loaded);
  return true;
}

}  // namespace wc
