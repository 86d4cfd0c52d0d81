// The setup stage: the run's world (simulator, renderer, roadmap), its learner, the abstractions
// and skills of `abstractions.load` as the first members of Φ, and the run logs.
#include <algorithm>
#include <chrono>
#include <sstream>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "skillab/clusterer.hpp"
#include "skillab/encoder.hpp"
#include "skillab/renderer.hpp"
#include "skillab/residual_encoder.hpp"
#include "skillab/simulator.hpp"
#include "stages.hpp"

namespace fs = std::filesystem;

namespace skillab::pipeline {

namespace {

// A module made from a stored abstraction, checked against this run's configuration.
Module module_from_store(Components& comps, const StoredAbstraction& st, const ImageSpec& spec,
                         const SourceLoc& where, int id) {
  const std::string enc_plugin = comps.plugin_name(PluginKind::Encoder);
  const std::string clu_plugin = comps.plugin_name(PluginKind::Clusterer);
  const std::string what = "abstractions.load: " + st.dir.string() + ": ";
  if (st.meta.encoder_plugin != enc_plugin)
    throw ConfigError(where, what + "made by encoder '" + st.meta.encoder_plugin +
                                 "', but this run uses encoder '" + enc_plugin + "'");
  if (st.meta.clusterer_plugin != clu_plugin)
    throw ConfigError(where, what + "made by clusterer '" + st.meta.clusterer_plugin +
                                 "', but this run uses clusterer '" + clu_plugin + "'");
  if (!(st.meta.image == spec))
    throw ConfigError(where, what + "made for images of " + std::to_string(st.meta.image.cameras) +
                                 " x " + std::to_string(st.meta.image.width) + " x " +
                                 std::to_string(st.meta.image.height) +
                                 ", but this run's renderer makes " + std::to_string(spec.cameras) +
                                 " x " + std::to_string(spec.width) + " x " +
                                 std::to_string(spec.height));
  if (st.meta.input_dim != spec.size())
    throw ConfigError(where, what + "input dimension " + std::to_string(st.meta.input_dim) +
                                 ", this run's observations have " + std::to_string(spec.size()));
  Module m;
  m.id = id;
  m.clusterer = comps.make<Clusterer>("loaded" + std::to_string(id));
  try {
    std::istringstream es(st.encoder_state);
    m.encoder = load_module_encoder(
        [&](bool residual) {
          const std::string stream = "loaded" + std::to_string(id);
          return residual ? comps.make_residual_encoder(stream) : comps.make<Encoder>(stream);
        },
        es);
    std::istringstream cs(st.clusterer_state);
    m.clusterer->load(cs);
  } catch (const std::exception& e) {
    throw ConfigError(where, what + "cannot be loaded under this run's configuration: " + e.what());
  }
  if (m.encoder->input_dim() != spec.size())
    throw ConfigError(where,
                      what + "the encoder expects " + std::to_string(m.encoder->input_dim()) +
                          " inputs, this run's observations have " + std::to_string(spec.size()));
  if (m.encoder->output_dim() != st.meta.output_dim)
    throw ConfigError(where,
                      what + "corrupted: the encoder's output dimension differs from its metadata");
  return m;
}

int option_index(const PipelineSettings& settings, const std::string& name) {
  for (std::size_t i = 0; i < settings.options.size(); ++i)
    if (settings.options[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

Loaded load_abstractions(Components& comps, const PipelineSettings& s, const ImageSpec& spec) {
  Loaded out;
  for (std::size_t i = 0; i < s.load.paths.size(); ++i) {
    LoadedSet set = load_path(fs::path(s.load.paths[i]), s.load.locs[i]);
    const std::size_t base = out.modules.size();
    for (auto& a : set.abstractions) {
      out.modules.push_back(module_from_store(comps, a, spec, s.load.locs[i],
                                              static_cast<int>(out.modules.size()) + 1));
      out.abstractions.push_back(std::move(a));
    }
    for (auto& k : set.skills) {
      int idx = -1;
      for (std::size_t j = base; j < out.abstractions.size(); ++j)
        if (out.abstractions[j].meta.id == k.skill.abstraction) idx = static_cast<int>(j);
      if (idx < 0) {
        std::string ids;
        for (std::size_t j = base; j < out.abstractions.size(); ++j)
          ids += (ids.empty() ? "" : ", ") + std::to_string(out.abstractions[j].meta.id);
        throw ConfigError(s.load.locs[i],
                          "abstractions.load: skill " + k.dir.string() +
                              " is made on abstraction " + std::to_string(k.skill.abstraction) +
                              ", which is not among the abstractions loaded from " +
                              s.load.paths[i] + " (ids: " + (ids.empty() ? "none" : ids) + ")");
      }
      out.skill_module.push_back(idx);
      out.skills.push_back(std::move(k));
    }
  }
  return out;
}

void setup(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st) {
  st.options = settings.options;
  auto sim = st.comps.make<Simulator>("main");
  auto ren = st.comps.make<Renderer>("main");
  st.roadmap_builder = st.comps.make<RoadmapBuilder>("main");
  st.learner = st.comps.make<Learner>("main");
  st.spec = ren->spec();
  st.encoder_plugin = st.comps.plugin_name(PluginKind::Encoder);
  // A residual module's settings were checked by validate_experiment (its encoder is first made
  // after the first freeze); a map no module will read is said.
  if (!settings.curiosity.residual && st.comps.has_residual_encoder())
    spdlog::warn(
        "encoder.residual is read only with curiosity.residual: true; this run's modules "
        "all use the encoder section without it");
  st.clusterer_plugin = st.comps.plugin_name(PluginKind::Clusterer);

  Loaded loaded = load_abstractions(st.comps, settings, st.spec);

  const auto tr = Clock::now();
  st.roadmap = st.roadmap_builder->build(sim->kinematics(), st.comps.cache_dir());
  spdlog::info("roadmap: {} x {} nodes{} ({:.1f} s)", st.roadmap.cols, st.roadmap.rows,
               st.roadmap.from_cache ? " from the cache" : "",
               std::chrono::duration<double>(Clock::now() - tr).count());
  if (st.roadmap.cols < 1 || st.roadmap.rows < 1)
    throw std::runtime_error("the roadmap has no nodes");
  st.cols = st.roadmap.cols;
  st.rows = st.roadmap.rows;
  sim->set_roadmap(st.roadmap);
  st.world = std::make_unique<World>(sim, ren, st.cols, st.rows);
  use_threads(*st.world, settings.threads);
  for (const auto& o : st.options) {
    if (o.kind == OptionKind::BiasedExplore && o.bound) {
      const auto m = option_cells(o, st.cols, st.rows);
      if (std::none_of(m.begin(), m.end(), [](char c) { return c != 0; }))
        throw ConfigError("option '" + o.name + "': no cell of its region lies on the " +
                          std::to_string(st.cols) + " x " + std::to_string(st.rows) + " grid");
    }
  }

  for (std::size_t i = 0; i < loaded.modules.size(); ++i) {
    FrozenInfo f;
    f.module = std::move(loaded.modules[i]);
    f.meta = loaded.abstractions[i].meta;
    f.meta.id = f.module.id;
    f.encoder_state = loaded.abstractions[i].encoder_state;
    f.clusterer_state = loaded.abstractions[i].clusterer_state;
    f.loaded = true;
    f.option = option_index(settings, f.meta.option);
    spdlog::info("loaded abstraction {} (option '{}') from {}", f.module.id, f.meta.option,
                 f.meta.source);
    st.frozen.push_back(std::move(f));
    st.next_module_id = std::max(st.next_module_id, st.frozen.back().module.id + 1);
  }
  for (std::size_t i = 0; i < loaded.skills.size(); ++i) {
    SkillInfo k;
    k.skill = loaded.skills[i].skill;
    k.frozen = loaded.skill_module[i];
    k.skill.abstraction = st.frozen[static_cast<std::size_t>(k.frozen)].module.id;
    k.skill.id = static_cast<int>(st.skills.size()) + 1;
    k.loaded = true;
    if (k.skill.space.cols != st.cols || k.skill.space.rows != st.rows)
      throw ConfigError(settings.load.locs.empty() ? SourceLoc{} : settings.load.locs[0],
                        "abstractions.load: skill " + loaded.skills[i].dir.string() +
                            " was made for a " + std::to_string(k.skill.space.cols) + " x " +
                            std::to_string(k.skill.space.rows) + " grid, this run's roadmap is " +
                            std::to_string(st.cols) + " x " + std::to_string(st.rows));
    st.skills.push_back(std::move(k));
  }

  // A resumed run's logs are reopened where its checkpoint left them (restore_checkpoint).
  if (!req.resume) open_run_logs(req, settings, st);
}

}  // namespace skillab::pipeline
