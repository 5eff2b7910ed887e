#include <stdexcept>

#include "engine/core/error.hpp"
#include "engine/op/operation.hpp"
#include "engine/op/params.hpp"

namespace plushie {

void OperationRegistry::add(std::string name, std::string summary, OperationFactory factory,
                            std::vector<Refusal> refusals) {
  if (contains(name)) throw std::logic_error("operation registered twice: " + name);
  if (refusals.empty()) throw std::logic_error("operation " + name + " registers no inputs it must refuse");
  entries_.push_back({std::move(name), std::move(summary), std::move(factory), std::move(refusals)});
}

bool OperationRegistry::contains(std::string_view name) const {
  for (const auto& e : entries_)
    if (e.name == name) return true;
  return false;
}

std::unique_ptr<Operation> OperationRegistry::make(std::string_view name, const OpInput& input) const {
  for (const auto& e : entries_)
    if (e.name == name) return e.factory(input);
  std::string known;
  for (const auto& e : entries_) known += (known.empty() ? "" : ", ") + e.name;
  throw InputError("unknown operation \"" + params::printable_name(name) + "\" (known: " + known + ")");
}

}  // namespace plushie
