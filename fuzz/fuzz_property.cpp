// Feeds a property file through the whole text-to-verdict path: lang::parse, the diagnostics'
// formatter, lang::check against the signature of a small fixed model (the one the docs and
// tests/lang's golden files are written against: variables x, y, speed; labels "bad", "goal";
// atoms occupied, relspeed, dist; reward structures "time" and an unnamed one), the printer,
// the canonicaliser, and checker::check on that model with a time-varying environment.
#include <cstdint>
#include <string>
#include <variant>

#include "checker/check.hpp"
#include "checker/signature.hpp"
#include "fuzz/fuzz_support.hpp"
#include "lang/check.hpp"
#include "lang/parse.hpp"
#include "models/dtmc.hpp"
#include "models/environment.hpp"
#include "properties/canonical.hpp"
#include "properties/diagnostic.hpp"
#include "properties/printer.hpp"

namespace {

using namespace hrisk;

models::Dtmc small_model() {
  models::DtmcBuilder b(4);
  b.add_transition(0, 1, 0.5);
  b.add_transition(0, 2, 0.5);
  b.add_transition(1, 1, 1);
  b.add_transition(2, 0, 0.25);
  b.add_transition(2, 3, 0.75);
  b.add_transition(3, 3, 1);
  b.set_initial_states({0});
  b.set_label("bad", {false, true, false, false});
  b.set_label("goal", {false, false, false, true});
  using Type = models::StateVariable::Type;
  b.add_variable({"x", Type::integer, {0, 1, 2, 3}});
  b.add_variable({"y", Type::integer, {0, -1, 1, 0}});
  b.add_variable({"speed", Type::real, {0.0, 0.5, 1.25, 2.0}});
  std::vector<models::BuildProblem> problems;
  auto model = std::move(b).build({}, problems);
  if (!model) std::abort();
  if (!model->add_rewards({"time", {1, 1, 1, 0}, {}}).empty()) std::abort();
  if (!model->add_rewards({"", {}, std::vector<double>(model->num_transitions(), 0.5)}).empty())
    std::abort();
  return *std::move(model);
}

/// The time-varying atoms: values that change with the step, so that per-step sets differ.
class StepEnvironment final : public models::Environment {
 public:
  std::vector<models::AtomInfo> atoms() const override {
    return {{"occupied", true}, {"relspeed", false}, {"dist", false}};
  }
  void evaluate(std::size_t atom, std::size_t step, std::span<double> values) const override {
    for (std::size_t s = 0; s < values.size(); ++s) {
      const double k = static_cast<double>((s + step) % 4);
      values[s] = atom == 0 ? (k == 1 ? 1 : 0) : atom == 1 ? 0.25 * k : 1.0 - 0.3 * k;
    }
  }
};

void canonicalise_all(const properties::Expr& e);

void canonicalise_all(const properties::ExprPtr& e) {
  if (e) canonicalise_all(*e);
}

void canonicalise_all(const properties::Expr& e) {
  std::visit(
      [](const auto& n) {
        using T = std::decay_t<decltype(n)>;
        if constexpr (std::is_same_v<T, properties::Unary>) {
          canonicalise_all(n.operand);
        } else if constexpr (std::is_same_v<T, properties::Binary>) {
          canonicalise_all(n.lhs);
          canonicalise_all(n.rhs);
        } else if constexpr (std::is_same_v<T, properties::Call>) {
          for (const auto& a : n.args) canonicalise_all(a);
        } else if constexpr (std::is_same_v<T, properties::ProbOp>) {
          const auto c = properties::canonicalise(*n.path);
          (void)c;
          canonicalise_all(n.path->lhs);
          canonicalise_all(n.path->rhs);
        } else if constexpr (std::is_same_v<T, properties::Filter>) {
          canonicalise_all(n.property);
          canonicalise_all(n.states);
        } else if constexpr (std::is_same_v<T, properties::SteadyOp>) {
          canonicalise_all(n.formula);
        }
      },
      e.node);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const models::Dtmc model = small_model();
  static const StepEnvironment environment;
  static const properties::Signature signature = checker::signature_of(model, &environment);
  const std::string text(fuzz::as_text(data, size));
  const properties::Source source{"fuzz.pctl", text};

  auto parsed = lang::parse(text);
  (void)properties::format(parsed.diagnostics, source);
  if (!parsed.file) return 0;
  (void)properties::print(*parsed.file);
  auto checked = lang::check(*parsed.file, signature, {}, text);
  (void)properties::format(checked.diagnostics, source);
  checker::CheckOptions options;
  options.max_work = 10'000'000;  // a few milliseconds on four states
  for (const auto& p : checked.properties) {
    (void)properties::print(*p.expr);
    canonicalise_all(*p.expr);
    (void)checker::check(model, *p.expr, &environment, options);
  }
  return 0;
}
