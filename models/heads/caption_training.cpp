#include "models/heads/caption_training.h"

#include <cmath>

#include <spdlog/spdlog.h>

#include "models/heads/training_support.h"
#include "models/optim/adamw.h"
#include "models/train/episode_data.h"
#include "sim/instructions.h"
#include "sim/split.h"
#include "sim/state.h"

namespace clasp::heads {

using namespace internal;
GrammarPhrasings grammar_phrasings() {
  GrammarPhrasings out;
  for (const auto& label : sim::all_labels())
    for (auto& p : sim::all_phrasings(label))
      if (!sim::phrasing_held_out(p)) {
        out.sentences.push_back(std::move(p));
        out.labels.push_back(label);
      }
  return out;
}

std::vector<std::string> grammar_sentences() { return grammar_phrasings().sentences; }

std::vector<std::vector<int>> lm_corpus(const std::string& kind, const models::Tokenizer& tokenizer,
                                        const sim::Dataset& data) {
  std::vector<std::vector<int>> out;
  if (kind == "train") {
    for (const auto& e : data.episodes)
      for (const auto& p : e.phrasings) out.push_back(tokenizer.encode(p, false, false));
  } else if (kind == "grammar") {
    for (const auto& p : grammar_sentences()) out.push_back(tokenizer.encode(p, false, false));
  } else {
    throw Error(ErrorCode::kInvalidArgument,
                "LM corpus must be \"train\" or \"grammar\", got \"" + kind + "\"");
  }
  return out;
}

void pretrain_lm(Heads& h, const std::vector<std::vector<int>>& corpus, TrainStats* stats,
                 bool progress) {
  CLASP_CHECK(!corpus.empty(), "heads training: empty LM corpus");
  const auto& t = h.config.train;
  Rng rng = Rng::stream(t.seed, 11);
  Tail tail;
  models::ParamList<float> p;
  h.lm.collect(p);
  models::AdamW opt({.lr = t.lr, .weight_decay = 0.01, .clip_norm = 1.0});
  StageBar bar(progress, "lm", t.lm_steps);
  for (int s = 0; s < t.lm_steps; ++s) {
    std::vector<std::vector<int>> batch;
    for (int i = 0; i < t.batch_size; ++i) batch.push_back(corpus[rng.below(corpus.size())]);
    models::zero_grads(p);
    Rng drop = Rng::stream(t.seed, 1000000u + static_cast<uint64_t>(s));
    tail.add(caption::lm_loss(h.lm, caption::make_lm_batch(batch, 0), true, &drop));
    opt.step(p, lr_at(t.lr, s, t.lm_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->lm_loss = tail.mean_last();
    stats->lm_loss_first = tail.mean_first();
  }
}

std::string canonical_phrasing(const sim::SemanticLabel& label) {
  for (auto& p : sim::all_phrasings(label))
    if (!sim::phrasing_held_out(p)) return std::move(p);
  throw Error(ErrorCode::kInvalidArgument,
              "canonical phrasing: every phrasing of " + label.key() + " has a held-out word");
}

CaptionTargetFn caption_target_fn(const HeadsTrainConfig& t, const models::Tokenizer& tokenizer) {
  if (t.caption_target == "instruction") return {};
  CLASP_CHECK(t.caption_target == "canonical", "heads training: unknown caption_target \"",
              t.caption_target, "\"");
  return [&tokenizer](const std::vector<int>& caption, const std::optional<sim::SemanticLabel>& label) {
    CLASP_CHECK(label.has_value(), "heads training: canonical caption target of '",
                tokenizer.decode(caption), "', which carries no label");
    return tokenizer.encode(canonical_phrasing(*label), false, false);
  };
}

namespace {

// The modality gap as the training episodes measure it (caption_text_shift): mean(z_b - z_l).
// Logged for every text-row run, applied only with caption_text_shift (`shifted`).
Eigen::RowVectorXf modality_gap(const std::vector<EncodedEpisode>& episodes, bool shifted) {
  const Eigen::Index width = episodes[0].z_b_mu.cols();
  Eigen::RowVectorXf gap = Eigen::RowVectorXf::Zero(width);
  for (const auto& e : episodes) {
    CLASP_CHECK(e.z_l_mu.cols() == width,
                "heads training: caption_text_share > 0 needs the episodes' text embeddings");
    gap += e.z_b_mu.row(0) - e.z_l_mu.row(0);
  }
  gap /= static_cast<float>(episodes.size());
  double cos = 0, resid = 0;
  for (const auto& e : episodes) {
    const auto b = e.z_b_mu.row(0), l = e.z_l_mu.row(0);
    cos += b.dot(l) / std::max(b.norm() * l.norm(), 1e-12f);
    resid += (b - l - gap).squaredNorm();
  }
  spdlog::info("caption: modality gap on {} training episodes: mean cos(z_b, z_l) {:.3f}, "
               "|mean(z_b - z_l)| {:.3f}, residual sd per dimension {:.4f}{}",
               episodes.size(), cos / episodes.size(), gap.norm(),
               std::sqrt(resid / (episodes.size() * width)),
               shifted ? " (text rows shifted by the mean)" : "");
  return gap;
}

}  // namespace

void train_caption_head(Heads& h, bool sample, const std::vector<EncodedEpisode>& episodes,
                        TrainStats* stats, bool progress, const std::vector<EncodedEpisode>& texts,
                        const CaptionTargetFn& target) {
  CLASP_CHECK(!episodes.empty(), "heads training: no episodes");
  const auto& t = h.config.train;
  // The text side of the batches (train.caption_text_share): the given sentences, or else the
  // episodes' own instructions.
  const auto& text_side = texts.empty() ? episodes : texts;
  const bool with_text = t.caption_text_share > 0;
  CLASP_CHECK(!with_text || t.caption_text_corpus != "grammar" || !texts.empty(),
              "heads training: caption_text_corpus \"grammar\" needs its sentences "
              "(prepare_caption_texts)");
  if (with_text)
    for (const auto& e : text_side)
      CLASP_CHECK(e.z_l_mu.cols() == episodes[0].z_b_mu.cols() && !e.caption.empty(),
                  "heads training: caption_text_share > 0 needs a text embedding and a caption per "
                  "sentence");
  const Eigen::RowVectorXf gap =
      with_text ? modality_gap(episodes, t.caption_text_shift)
                : Eigen::RowVectorXf(Eigen::RowVectorXf::Zero(episodes[0].z_b_mu.cols()));
  // The sentences the rows learn (`target`), mapped once.
  std::vector<std::vector<int>> episode_says, text_says;
  if (target) {
    for (const auto& e : episodes) episode_says.push_back(target(e.caption, e.label));
    if (with_text)
      for (const auto& x : text_side) text_says.push_back(target(x.caption, x.label));
  }
  Rng rng = Rng::stream(t.seed, 12);
  Rng extra = Rng::stream(t.seed, 16);  // text rows and noise: the paper's stream stays as it was
  Tail tail;
  models::ParamList<float> mp, lp;
  h.mapper.collect(mp);
  h.lm.collect(lp);
  models::AdamW opt({.lr = t.lr, .weight_decay = 0.01, .clip_norm = 1.0});
  const Eigen::Index B = t.batch_size, D = episodes[0].z_b_mu.cols();
  StageBar bar(progress, "caption", t.caption_steps);
  for (int s = 0; s < t.caption_steps; ++s) {
    models::MatF z(B, D);
    std::vector<std::vector<int>> caps;
    for (Eigen::Index i = 0; i < B; ++i) {
      const size_t ei = rng.below(episodes.size());
      const auto& e = episodes[ei];
      z.row(i) = draw(e.z_b_mu, e.z_b_sigma, sample, rng);
      caps.push_back(target ? episode_says[ei] : e.caption);
      if (with_text && extra.bernoulli(t.caption_text_share)) {
        const size_t xi = extra.below(text_side.size());
        const auto& x = text_side[xi];
        z.row(i) = draw(x.z_l_mu, x.z_l_sigma, sample, extra);
        if (t.caption_text_shift) {
          const float n = z.row(i).norm();
          z.row(i) += gap;
          z.row(i) *= n / std::max(z.row(i).norm(), 1e-12f);
        }
        caps.back() = target ? text_says[xi] : x.caption;
      }
      if (t.caption_noise > 0)
        for (Eigen::Index d = 0; d < D; ++d)
          z(i, d) += static_cast<float>(t.caption_noise * extra.normal());
    }
    models::zero_grads(mp);
    const double loss = caption::caption_loss<float>(h.lm, h.mapper, z, caps, nullptr);
    models::zero_grads(lp);  // the decoder is frozen: its accumulated gradients are dropped
    tail.add(loss);
    opt.step(mp, lr_at(t.lr, s, t.caption_steps));
    bar.tick(s, tail.mean_last());
  }
  if (stats) {
    stats->caption_loss = tail.mean_last();
    stats->caption_loss_first = tail.mean_first();
  }
}

std::vector<EncodedEpisode> prepare_caption_texts(const models::ClaspModel& model,
                                              const HeadsTrainConfig& t) {
  if (t.caption_text_share <= 0 || t.caption_text_corpus != "grammar") return {};
  const auto [sentences, labels] = grammar_phrasings();
  const auto zl = model.encode_texts(sentences);
  std::vector<EncodedEpisode> out(sentences.size());
  for (size_t i = 0; i < sentences.size(); ++i) {
    out[i].z_l_mu = row_of(zl[i].mean);
    out[i].z_l_sigma = row_of(zl[i].sigma);
    out[i].caption = model.tokenizer().encode(sentences[i], false, false);
    out[i].label = labels[i];
  }
  return out;
}

}  // namespace clasp::heads
