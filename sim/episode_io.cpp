#include "sim/episode_io.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "common/binary_io.h"
#include "common/error.h"

namespace clasp::sim {
namespace {

// Sanity limits: a corrupt count must not make the reader allocate gigabytes.
constexpr uint64_t kMaxEpisodes = 10'000'000;
constexpr uint64_t kMaxSteps = 100'000;
constexpr uint64_t kMaxPhrasings = 100'000;
constexpr uint64_t kMaxFeatureDim = 4096;
constexpr uint64_t kMaxFrameBytes = 64u << 20;
constexpr size_t kMaxText = 4096;

// BoardState on disk: 8 x (x, y, yaw) + effector (x, y) + target (x, y) as doubles.
constexpr int kStateDoubles = kNumBlocks * 3 + 4;

void put_state(std::vector<double>& out, const BoardState& s) {
  for (const auto& b : s.blocks) {
    out.push_back(b.position.x);
    out.push_back(b.position.y);
    out.push_back(b.yaw);
  }
  out.push_back(s.effector.x);
  out.push_back(s.effector.y);
  out.push_back(s.effector_target.x);
  out.push_back(s.effector_target.y);
}

BoardState get_state(const double* v) {
  BoardState s;
  for (int i = 0; i < kNumBlocks; ++i) s.blocks[i] = {{v[3 * i], v[3 * i + 1]}, v[3 * i + 2]};
  const double* e = v + 3 * kNumBlocks;
  s.effector = {e[0], e[1]};
  s.effector_target = {e[2], e[3]};
  return s;
}

void write_episode(BinaryWriter& w, const Episode& e) {
  w.put<uint64_t>(e.id);
  w.put<uint64_t>(e.seed);
  w.put<uint8_t>(static_cast<uint8_t>(e.label.family));
  w.put<int8_t>(e.label.block);
  w.put<int8_t>(e.label.target_block);
  w.put<uint8_t>(e.success ? 1 : 0);
  w.put_string(e.label.location);
  w.put_vector(e.label.avoid_blocks);
  w.put_string(e.instruction);
  w.put<uint64_t>(e.phrasings.size());
  for (const auto& p : e.phrasings) w.put_string(p);
  CLASP_CHECK(e.states.size() == e.actions.size() + 1, "episode ", e.id, ": ", e.states.size(),
              " states for ", e.actions.size(), " actions (need T+1)");
  CLASP_CHECK(e.features.size() == e.states.size() * static_cast<size_t>(e.feature_dim),
              "episode ", e.id, ": features hold ", e.features.size(), " floats, expected (T+1) x ",
              e.feature_dim);
  CLASP_CHECK(e.frames.empty() || e.frames.size() == e.states.size(), "episode ", e.id, ": ",
              e.frames.size(), " frames for ", e.states.size(), " states");
  std::vector<double> states;
  states.reserve(e.states.size() * kStateDoubles);
  for (const auto& s : e.states) put_state(states, s);
  w.put_vector(states);
  std::vector<double> actions;
  for (const auto& a : e.actions) {
    actions.push_back(a.x);
    actions.push_back(a.y);
  }
  w.put_vector(actions);
  w.put<int32_t>(e.feature_dim);
  w.put_vector(e.features);
  w.put<uint64_t>(e.frames.size());
  for (const auto& f : e.frames) w.put_vector(f);
}

Episode read_episode(BinaryReader& r) {
  Episode e;
  e.id = r.get<uint64_t>("episode id");
  e.seed = r.get<uint64_t>("episode seed");
  const uint8_t fam = r.get<uint8_t>("label family");
  CLASP_CHECK_CODE(fam < kNumTaskFamilies, ErrorCode::kCorrupt, r.path(), ": episode ", e.id,
                   " has task family ", int(fam), " (max ", kNumTaskFamilies - 1, ")");
  e.label.family = static_cast<TaskFamily>(fam);
  e.label.block = r.get<int8_t>("label block");
  e.label.target_block = r.get<int8_t>("label target block");
  CLASP_CHECK_CODE(e.label.block >= 0 && e.label.block < kNumBlocks && e.label.target_block >= -1 &&
                       e.label.target_block < kNumBlocks,
                   ErrorCode::kCorrupt, r.path(), ": episode ", e.id, " has block index out of range");
  e.success = r.get<uint8_t>("success") != 0;
  e.label.location = r.get_string("label location", kMaxText);
  e.label.avoid_blocks = r.get_vector<int8_t>("label avoid blocks", kNumBlocks);
  e.instruction = r.get_string("instruction", kMaxText);
  const uint64_t np = r.get<uint64_t>("phrasing count");
  CLASP_CHECK_CODE(np <= kMaxPhrasings, ErrorCode::kCorrupt, r.path(), ": episode ", e.id, " claims ",
                   np, " phrasings");
  e.phrasings.reserve(np);
  for (uint64_t i = 0; i < np; ++i) e.phrasings.push_back(r.get_string("phrasing", kMaxText));
  const auto states = r.get_vector<double>("states", (kMaxSteps + 1) * kStateDoubles);
  CLASP_CHECK_CODE(states.size() % kStateDoubles == 0 && !states.empty(), ErrorCode::kCorrupt, r.path(),
                   ": episode ", e.id, " states array has ", states.size(), " doubles");
  for (size_t i = 0; i < states.size(); i += kStateDoubles) e.states.push_back(get_state(&states[i]));
  const auto actions = r.get_vector<double>("actions", 2 * kMaxSteps);
  CLASP_CHECK_CODE(actions.size() == 2 * (e.states.size() - 1), ErrorCode::kCorrupt, r.path(), ": episode ",
                   e.id, " has ", actions.size() / 2, " actions for ", e.states.size(), " states");
  for (size_t i = 0; i < actions.size(); i += 2) e.actions.push_back({actions[i], actions[i + 1]});
  const int32_t fd = r.get<int32_t>("feature dim");
  CLASP_CHECK_CODE(fd >= 0 && static_cast<uint64_t>(fd) <= kMaxFeatureDim, ErrorCode::kCorrupt, r.path(),
                   ": episode ", e.id, " feature dim ", fd);
  e.feature_dim = fd;
  e.features = r.get_vector<float>("features", (kMaxSteps + 1) * kMaxFeatureDim);
  CLASP_CHECK_CODE(e.features.size() == e.states.size() * static_cast<size_t>(fd), ErrorCode::kCorrupt,
                   r.path(), ": episode ", e.id, " features size ", e.features.size(), " != ",
                   e.states.size(), " x ", fd);
  const uint64_t nf = r.get<uint64_t>("frame count");
  CLASP_CHECK_CODE(nf == 0 || nf == e.states.size(), ErrorCode::kCorrupt, r.path(), ": episode ", e.id,
                   " has ", nf, " frames for ", e.states.size(), " states");
  for (uint64_t i = 0; i < nf; ++i) e.frames.push_back(r.get_vector<uint8_t>("frame", kMaxFrameBytes));
  return e;
}

}  // namespace

Dataset decode_episodes(const std::string& path) {
  BinaryReader r = BinaryReader::open(path, kEpisodesMagic, kEpisodesVersion, kEpisodesVersion);
  Dataset d;
  d.split = r.get_string("split", kMaxText);
  const uint64_t n = r.get<uint64_t>("episode count");
  CLASP_CHECK_CODE(n <= kMaxEpisodes, ErrorCode::kCorrupt, path, ": claims ", n, " episodes");
  d.episodes.reserve(n);
  for (uint64_t i = 0; i < n; ++i) d.episodes.push_back(read_episode(r));
  r.expect_end();
  return d;
}

void save_dataset(const std::string& dir, const Dataset& d) { save_dataset(dir, d, DatasetInfo{}); }

void save_dataset(const std::string& dir, const Dataset& d, const DatasetInfo& info) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  CLASP_CHECK_CODE(!ec, ErrorCode::kIo, "cannot create dataset directory ", dir, ": ", ec.message());
  BinaryWriter w;
  w.put_string(d.split);
  w.put<uint64_t>(d.episodes.size());
  for (const auto& e : d.episodes) write_episode(w, e);
  w.commit(dir + "/episodes.bin", kEpisodesMagic, kEpisodesVersion);

  nlohmann::json m;
  m["format"] = "clasp-dataset";
  m["episodes_file"] = "episodes.bin";
  m["version"] = kEpisodesVersion;
  m["split"] = d.split;
  m["count"] = d.episodes.size();
  m["seed"] = info.seed;
  m["feature_source"] = info.feature_source;
  m["frames"] = info.frames;
  m["feature_dim"] = d.episodes.empty() ? 0 : d.episodes.front().feature_dim;
  std::map<std::string, std::pair<int, int>> fam;  // family -> (successes, episodes)
  uint64_t steps = 0, successes = 0;
  for (const auto& e : d.episodes) {
    auto& f = fam[std::string(family_name(e.label.family))];
    f.first += e.success;
    f.second += 1;
    successes += e.success;
    steps += e.actions.size();
  }
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [name, sf] : fam)
    per[name] = {{"episodes", sf.second}, {"successes", sf.first},
                 {"success_rate", sf.second ? double(sf.first) / sf.second : 0.0}};
  m["success_per_family"] = per;
  m["success_rate"] = d.episodes.empty() ? 0.0 : double(successes) / d.episodes.size();
  m["total_steps"] = steps;
  const std::string text = m.dump(2) + "\n";
  write_file_atomic(dir + "/manifest.json",
                    std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

Dataset load_dataset(const std::string& dir) {
  const std::string path = dir + "/episodes.bin";
  CLASP_CHECK_CODE(std::filesystem::exists(path), ErrorCode::kNotFound, "dataset ", dir,
                   ": no episodes.bin (is it a dataset directory?)");
  return decode_episodes(path);
}

}  // namespace clasp::sim
