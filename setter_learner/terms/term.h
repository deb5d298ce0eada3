// The setter's loss as a weighted sum of terms (paper section 3.3: validity, feasibility,
// coverage, desirability; plus the adopted remedy's entropy floor and support barrier), each
// registered by name. A term is one file: its options struct (switch, weight, its own knobs),
// the config table of its keys (config_table.h), a SetterTerm that turns the step's shared
// context into its loss and named stats, and one SetterTermRegistrar line that registers the
// term and its keys. The files are linked into every executable (setter_learner/CMakeLists.txt),
// so every process knows every term's keys. The trainer builds the context once per step
// (the batch's columns and features, this step's z, f, generated goals and log-densities) and
// optimises sum_k weight_k * loss_k over the enabled terms.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/check.h"
#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/models/real_nvp.h"
#include "common/models/setter_models.h"
#include "common/models/setter_net.h"
#include "common/nn/nn.h"
#include "common/base/meters.h"
#include "setter_learner/setter_example.h"

namespace ssc::setter {

// What every term's options have. `on` switches the term (lesions); `weight` scales its loss.
struct TermOptions {
  bool on = true;
  float weight = 1.f;
  virtual ~TermOptions() = default;
  virtual std::unique_ptr<TermOptions> Clone() const = 0;
  // Checks across keys (e.g. a lower bound below an upper one); each key's own range is its
  // table's, and SetterTermRegistration::check applies both. None by default.
  virtual Status Validate() const { return Status::Ok(); }
};

// CRTP helper for Clone.
template <class Derived>
struct TermOptionsOf : TermOptions {
  std::unique_ptr<TermOptions> Clone() const override {
    return std::make_unique<Derived>(static_cast<const Derived&>(*this));
  }
};

// The options of every registered term, by name (a copyable value: SetterOptions holds one).
class TermOptionsSet {
 public:
  TermOptionsSet();  // every registered term at its defaults
  TermOptionsSet(const TermOptionsSet& other);
  TermOptionsSet& operator=(const TermOptionsSet& other);
  TermOptionsSet(TermOptionsSet&&) noexcept = default;
  TermOptionsSet& operator=(TermOptionsSet&&) noexcept = default;

  // By the options type (its kName): Get<FeasibilityOptions>().form = ...
  template <class T>
  T& Get() {
    return Cast<T>(At(T::kName));
  }
  template <class T>
  const T& Get() const {
    return Cast<const T>(At(T::kName));
  }
  TermOptions& At(std::string_view name);  // a registered name (SSC_CHECK)
  const TermOptions& At(std::string_view name) const;
  void Set(const std::string& name, std::unique_ptr<TermOptions> options);
  // In name order, the order the trainer evaluates the terms in.
  const std::map<std::string, std::unique_ptr<TermOptions>, std::less<>>& all() const { return items_; }

 private:
  template <class T, class O>
  static T& Cast(O& o) {
    T* t = dynamic_cast<T*>(&o);
    SSC_CHECK_MSG(t != nullptr, std::string("setter term options of the wrong type for '") + T::kName + "'");
    return *t;
  }
  std::map<std::string, std::unique_ptr<TermOptions>, std::less<>> items_;
};

// One setter step, shared by every term. The trainer fills the first block before Prepare and
// the rest before Loss.
struct TermContext {
  TermContext(nn::Graph& graph_in, Rng& rng_in, const SetterBatch& batch_in, const models::SetterNetConfig& net_in,
              const models::RealNvp& flow_in, const models::Judge& judge_in, const models::WassersteinCritic* critic_in,
              double uniform_entropy_in, nn::Tensor features_in)
      : graph(graph_in), rng(rng_in), batch(batch_in), net(net_in), flow(flow_in), judge(judge_in), critic(critic_in),
        uniform_entropy(uniform_entropy_in), features(features_in) {}

  nn::Graph& graph;
  Rng& rng;
  const SetterBatch& batch;
  const models::SetterNetConfig& net;
  const models::RealNvp& flow;
  const models::Judge& judge;
  const models::WassersteinCritic* critic;  // desirability on, else nullptr
  double uniform_entropy = 0;               // sum log(high - low) of the goal box (nats)
  nn::Tensor features;                      // [n, F] of the batch's episodes; invalid when unconditioned

  // The step's generated goals S(z, f), one per batch row. Rows [k G, (k + 1) G) share the f
  // and episode of row k G when a term asked for groups of G (Prepare); the last n mod G rows
  // keep their own. leader[i]: the row whose f and episode row i takes.
  int64_t group = 1;
  std::vector<int> leader;
  std::vector<float> f, logit_f;  // [n]
  nn::Tensor gen_features;        // [n, F]: features of each row's leader (invalid when unconditioned)
  nn::Tensor goals;               // [n, d]
  nn::Tensor log_prob;            // [n, 1]: log p(S(z, f) | f)
  nn::Tensor mean_log_prob;       // scalar

  int64_t n() const { return batch.n; }
  int goal_dim() const { return net.goal_dim(); }
};

class SetterTerm {
 public:
  virtual ~SetterTerm() = default;
  // Before the goals are drawn: how many consecutive rows should share one f and one episode
  // (1: each its own). The trainer takes the largest request, capped at the batch size.
  virtual int64_t Prepare(const TermContext& ctx, NamedScalars& stats) { return 1; }
  // The term's loss before its weight (a scalar tensor on ctx.graph), or an invalid tensor
  // when it has nothing to say this step (e.g. validity without an achieved goal). The
  // trainer reports its value as "setter_loss.<name>"; extra stats go into `stats`.
  virtual nn::Tensor Loss(const TermContext& ctx, NamedScalars& stats) = 0;
};

// What a term may use when it is built: the nets' shapes, and the trainer's state store for
// what it must carry across steps and checkpoints (added as Init::Zeros entries).
struct TermSetup {
  const models::SetterNetConfig& net;
  nn::ParamStore& state;
};

struct SetterTermRegistration {
  std::string name;
  std::function<std::unique_ptr<TermOptions>()> defaults;
  std::function<Result<std::unique_ptr<TermOptions>>(const Config&)> from_config;  // checked as `check` does
  // The term's key ranges (its table's Check), then its own Validate(): for options built in code.
  std::function<Status(const TermOptions&)> check;
  std::function<std::unique_ptr<SetterTerm>(const TermOptions&, TermSetup&)> make;
};

// A duplicate name is a programmer error (aborts).
void RegisterSetterTerm(SetterTermRegistration registration);
const SetterTermRegistration* FindSetterTerm(std::string_view name);
std::vector<std::string> SetterTermNames();  // sorted

// Registers a term and its keys at static initialisation, at namespace scope in the term's file:
//   const SetterTermRegistrar<MyOptions, MyTerm> kRegistrar(MyKeys());
// Options: kName and a default constructor whose member initializers are the keys' defaults;
// Term(const Options&, TermSetup&). The options are read by the table (ConfigTable::Read), then
// `derive` sets what the keys imply without naming (a remedy is on when its weight is > 0).
template <class Options, class Term>
struct SetterTermRegistrar {
  explicit SetterTermRegistrar(const ConfigTable<Options>& keys, void (*derive)(Options&) = nullptr) {
    ConfigRegistry::Global().Add(keys.owner(), keys.keys());
    const auto check = [&keys](const TermOptions& o) -> Status {
      const Options& t = dynamic_cast<const Options&>(o);
      SSC_RETURN_IF_ERROR(keys.Check(t));
      return t.Validate();
    };
    RegisterSetterTerm(
        {Options::kName, [] { return std::unique_ptr<TermOptions>(std::make_unique<Options>()); },
         [&keys, derive, check](const Config& config) -> Result<std::unique_ptr<TermOptions>> {
           auto o = std::make_unique<Options>();
           SSC_RETURN_IF_ERROR(keys.ReadInto(config, *o));
           if (derive != nullptr) derive(*o);
           SSC_RETURN_IF_ERROR(check(*o));
           return std::unique_ptr<TermOptions>(std::move(o));
         },
         check,
         [](const TermOptions& o, TermSetup& setup) -> std::unique_ptr<SetterTerm> {
           return std::make_unique<Term>(dynamic_cast<const Options&>(o), setup);
         }});
  }
};

// Helpers the terms share.
// Rows `rows` of x [N, D] (contiguous runs become one slice each; all rows in order: x itself).
nn::Tensor SelectRows(nn::Tensor x, std::span<const int> rows);
float Logit(float f);

}  // namespace ssc::setter
