#include "server/clasp_model_adapter.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "common/checksum.h"
#include "models/heads/heads.h"
#include "models/caption/captioner.h"
#include "sim/render/frame_encoder.h"
#include "sim/state.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace clasp::server {

// The trained heads bundle (its LM, mapper and "caption" section) of models/.
using HeadsBundle = heads::Heads;

// One encoder behind a mutex: its thread-safety is not promised by sim/render.
struct ClaspModelAdapter::Frames {
  std::mutex mu;
  sim::render::FrameEncoder encoder;
};

// Inference through the heads is const and stateless (per-call caches), so no lock.
struct ClaspModelAdapter::Heads {
  HeadsBundle aux;
};

namespace {
// "<file name>@<crc32c of the file>", so status shows exactly which checkpoint is served.
std::string file_version(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> buf(1 << 20);
  uint32_t crc = 0;
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    crc = crc32c(buf.data(), static_cast<size_t>(in.gcount()), crc);
  }
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", crc);
  return std::filesystem::path(path).filename().string() + "@" + hex;
}

api::Embedding to_api(models::GaussianEmbedding&& g) { return {std::move(g.mean), std::move(g.sigma)}; }

// One OpenMP thread for a request's model work, on the calling worker thread only (restored on
// exit). A request's matrices are tiny (a text is ~12 tokens x 64), yet some of Eigen's products
// are big enough for it to open a parallel region, which on a loaded 2-core machine waits for a
// second core to be scheduled: a text encode took p50 44 ms with the default thread count and
// 42 us with one (server_load's BM_InProcessEncodeText*, load ~6, docs/service.md); captioning,
// 7.4 s vs 0.15 s for server_clasp_model_adapter_test's ~10 beam-5 captions. The daemon
// parallelises across requests (its worker pool), not inside one.
struct OneOmpThread {
#ifdef _OPENMP
  int saved = omp_get_max_threads();
  OneOmpThread() { omp_set_num_threads(1); }
  ~OneOmpThread() { omp_set_num_threads(saved); }
#endif
};
}  // namespace

ClaspModelAdapter::ClaspModelAdapter(const std::string& path, const std::string& captioner_path)
    : model_(models::ClaspModel::load(path)), version_(file_version(path)) {
  if (model_.feature_dim() == sim::kStateDim) frames_ = std::make_unique<Frames>();
  if (captioner_path.empty()) return;
  heads_ = std::make_unique<Heads>(Heads{HeadsBundle::load(captioner_path)});
  const auto& cfg = heads_->aux.config;
  // Heads trained on another model would load and decode nonsense: the widths must agree.
  CLASP_CHECK(cfg.lm.vocab == model_.tokenizer().size(), "captioner '", captioner_path, "' has a vocabulary of ",
              cfg.lm.vocab, " tokens, the model's tokenizer ", model_.tokenizer().size());
  CLASP_CHECK(cfg.mapper.z_dim == model_.embed_dim(), "captioner '", captioner_path, "' takes embeddings of width ",
              cfg.mapper.z_dim, ", the model makes ", model_.embed_dim());
  CLASP_CHECK(cfg.lm.max_len > cfg.mapper.prefix_len, "captioner '", captioner_path, "': LM max_len ",
              cfg.lm.max_len, " leaves no room after a prefix of ", cfg.mapper.prefix_len);
  version_ += "+" + file_version(captioner_path);
  if (cfg.caption.enabled)
    spdlog::info("captioner '{}': n-best re-ranked in the aligned space (LM weight {}){}", captioner_path,
                 cfg.caption.lm_weight,
                 cfg.caption.well_formed_first ? ", instructions of the grammar first" : "");
  else
    spdlog::info("captioner '{}': n-best by log-probability (heads without a \"caption\" section)", captioner_path);
}

ClaspModelAdapter::~ClaspModelAdapter() = default;

bool ClaspModelAdapter::reranks() const { return heads_ != nullptr && heads_->aux.config.caption.enabled; }

api::Embedding ClaspModelAdapter::encode_text(std::string_view text) {
  const OneOmpThread one;
  return to_api(model_.encode_text(text));
}

api::Embedding ClaspModelAdapter::encode_behaviour(std::span<const float> features, std::span<const float> actions,
                                                   uint32_t steps) {
  const OneOmpThread one;
  return to_api(model_.encode_behaviour(features, actions, static_cast<int>(steps)));
}

std::vector<api::Caption> ClaspModelAdapter::caption(const api::Embedding& z, uint32_t beam, uint32_t n_best,
                                                     uint32_t max_length) {
  CLASP_CHECK_CODE(heads_ != nullptr, ErrorCode::kUnsupported, "this daemon has no captioner configured");
  const auto& aux = heads_->aux;
  const int d = model_.embed_dim();
  CLASP_CHECK(z.mean.size() == static_cast<size_t>(d), "caption: embedding of width ", z.mean.size(),
              ", the model's is ", d);
  // The request's ranges were checked at the service boundary (server/validate.cpp).
  CLASP_ASSERT(beam >= 1 && n_best >= 1 && n_best <= beam && max_length >= 1, "caption: beam ", beam, ", n_best ",
               n_best, ", max_length ", max_length);
  CLASP_CHECK(std::all_of(z.mean.begin(), z.mean.end(), [](float v) { return std::isfinite(v); }),
              "caption: non-finite embedding");
  // Captions are decoded from the mean, as in the evaluation (docs/captioning.md).
  models::MatF zm(1, d);
  for (int i = 0; i < d; ++i) zm(0, i) = z.mean[static_cast<size_t>(i)];
  caption::BeamOptions o;
  o.beam_width = static_cast<int>(beam);
  o.n_best = static_cast<int>(n_best);
  // Not a limit of the request: the LM has positions for this many tokens after the prefix.
  o.max_length = static_cast<int>(std::min<uint32_t>(max_length, aux.config.lm.max_len - aux.config.mapper.prefix_len));
  o.length_penalty = 1;
  const OneOmpThread one;
  // The heads' "caption" section decides the order (caption::caption_nbest, as the evaluation):
  // re-ranked in the aligned space by the model's own text encoder, or, in older heads without
  // it, the beam's n-best by summed log-probability.
  const caption::TextEmbedFn embed = [this](const std::vector<std::vector<int>>& captions) {
    std::vector<std::string> texts;
    for (const auto& c : captions) texts.push_back(model_.tokenizer().decode(c));
    const auto zl = model_.encode_texts(texts);
    models::MatF m(static_cast<Eigen::Index>(zl.size()), model_.embed_dim());
    for (size_t i = 0; i < zl.size(); ++i)
      for (int k = 0; k < model_.embed_dim(); ++k)
        m(static_cast<Eigen::Index>(i), k) = zl[i].mean[static_cast<size_t>(k)];
    return m;
  };
  auto hyps = caption::caption_nbest(aux.lm, aux.mapper, zm, o, aux.config.caption, embed,
                                     caption::grammar_parser(model_.tokenizer()));
  if (!aux.config.caption.enabled)
    std::stable_sort(hyps.begin(), hyps.end(), [](const caption::Hypothesis& a, const caption::Hypothesis& b) {
      return a.log_prob > b.log_prob;
    });
  std::vector<api::Caption> out;
  for (const auto& h : hyps)
    out.push_back({model_.tokenizer().decode(caption::caption_words(h.tokens)), static_cast<float>(h.log_prob)});
  return out;
}

std::vector<float> ClaspModelAdapter::encode_frames(const std::vector<std::vector<uint8_t>>& frames) {
  CLASP_CHECK_CODE(frames_ != nullptr, ErrorCode::kUnsupported,
                   "this model's features are not frame-encoder features: send per-step features");
  const size_t f = static_cast<size_t>(model_.feature_dim());
  std::vector<float> out(frames.size() * f);
  std::lock_guard lock(frames_->mu);
  for (size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat img = cv::imdecode(cv::Mat(1, static_cast<int>(frames[i].size()), CV_8UC1,
                                             const_cast<uint8_t*>(frames[i].data())),
                                     cv::IMREAD_COLOR);
    CLASP_CHECK(!img.empty(), "frame ", i, " is not a decodable PNG/JPEG image");
    frames_->encoder.encode(img, std::span<float>(out.data() + i * f, f));
  }
  return out;
}

}  // namespace clasp::server
