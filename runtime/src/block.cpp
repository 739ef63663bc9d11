#include "plcrt/runtime/block.hpp"

#include <stdexcept>

#include <algorithm>
#include <cmath>

namespace plcrt {

const char* block_status_name(BlockStatus s) {
  switch (s) {
    case BlockStatus::Ok: return "ok";
    case BlockStatus::NonFiniteInput: return "non-finite input";
    case BlockStatus::NonFiniteOutput: return "non-finite output";
    case BlockStatus::DomainError: return "input outside the block's domain";
    case BlockStatus::NumericalFailure: return "numerical failure";
    case BlockStatus::Tripped: return "tripped";
  }
  return "?";
}

int Block::input_index(const std::string& name) const {
  for (std::size_t i = 0; i < inputs_.size(); ++i) if (inputs_[i].name == name) return static_cast<int>(i);
  return -1;
}
int Block::output_index(const std::string& name) const {
  for (std::size_t i = 0; i < outputs_.size(); ++i) if (outputs_[i].name == name) return static_cast<int>(i);
  return -1;
}

bool Block::feedthrough(int out, int in) const {
  auto it = feed_.find(out);
  if (it == feed_.end()) return true;
  return std::find(it->second.begin(), it->second.end(), in) != it->second.end();
}

bool Block::any_feedthrough(int in) const {
  for (std::size_t o = 0; o < outputs_.size(); ++o) if (feedthrough(static_cast<int>(o), in)) return true;
  return false;
}

void Block::initialize(State s) const {
  std::fill(s.x.begin(), s.x.end(), 0.0);
  std::fill(s.w.begin(), s.w.end(), 0);
}

void Block::update(const ScanInfo&, In, State) const {}

int Block::add_input(std::string name, int size, std::string unit, std::string doc) {
  inputs_.push_back({std::move(name), size, std::move(unit), std::move(doc)});
  return static_cast<int>(inputs_.size()) - 1;
}
int Block::add_output(std::string name, int size, std::string unit, std::string doc) {
  outputs_.push_back({std::move(name), size, std::move(unit), std::move(doc)});
  return static_cast<int>(outputs_.size()) - 1;
}
void Block::set_feedthrough(int out, std::vector<int> ins) { feed_[out] = std::move(ins); }
void Block::set_no_feedthrough() {
  for (std::size_t o = 0; o < outputs_.size(); ++o) feed_[static_cast<int>(o)] = {};
}

void Block::declare_state(const std::vector<StateVar>& reals, const std::vector<StateVar>& words) {
  state_elements_.clear();
  int off[2] = {0, 0};
  auto add = [&](const StateVar& v, bool word) {
    if (v.name.empty()) throw std::logic_error("declare_state: an element without a name");
    if (v.size < 0) throw std::logic_error("declare_state: element '" + v.name + "' has a negative size");
    for (const auto& e : state_elements_)
      if (e.name == v.name) throw std::logic_error("declare_state: element '" + v.name + "' declared twice");
    if (v.size == 0) return;
    state_elements_.push_back({v.name, v.size, word, off[word]});
    off[word] += v.size;
  };
  for (const auto& v : reals) add(v, false);
  for (const auto& v : words) add(v, true);
  state_reals_ = off[0];
  state_words_ = off[1];
}



}  // namespace plcrt
