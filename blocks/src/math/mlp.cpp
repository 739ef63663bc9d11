#include "plcrt/blocks/math/mlp.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

namespace plcrt::nn {

const std::vector<std::string>& activation_names() {
  static const std::vector<std::string> names{"tansig", "logsig", "purelin", "relu"};
  return names;
}

const char* activation_name(Activation a) {
  switch (a) {
    case Activation::Tansig: return "tansig";
    case Activation::Logsig: return "logsig";
    case Activation::Purelin: return "purelin";
    case Activation::Relu: return "relu";
  }
  return "?";
}

bool parse_activation(const std::string& name, Activation& out) {
  if (name == "tansig") out = Activation::Tansig;
  else if (name == "logsig") out = Activation::Logsig;
  else if (name == "purelin") out = Activation::Purelin;
  else if (name == "relu") out = Activation::Relu;
  else return false;
  return true;
}

double activate(Activation f, double n) {
  switch (f) {
    // Seed 000 eq (33): 2/(1+exp(-2n)) - 1, which is tanh(n) exactly in real arithmetic; std::tanh
    // is used because it keeps full relative accuracy near 0 where the quotient form cancels.
    case Activation::Tansig: return std::tanh(n);
    case Activation::Logsig: return 1.0 / (1.0 + std::exp(-n));
    case Activation::Purelin: return n;
    case Activation::Relu: return n > 0.0 ? n : 0.0;
  }
  return n;
}

double activate_derivative(Activation f, double n, double a) {
  switch (f) {
    case Activation::Tansig: return 1.0 - a * a;     // d tanh = 1 - tanh^2
    case Activation::Logsig: return a * (1.0 - a);   // d logsig = logsig (1 - logsig)
    case Activation::Purelin: return 1.0;
    case Activation::Relu: return n > 0.0 ? 1.0 : 0.0;  // subgradient 0 at the kink
  }
  return 1.0;
}

// ---------------------------------------------------------------------------------------------
// mapminmax

MapMinMax MapMinMax::fit(const Eigen::MatrixXd& s, double lo, double hi) {
  MapMinMax m;
  m.xmin = s.rowwise().minCoeff();
  m.xmax = s.rowwise().maxCoeff();
  m.ymin = lo;
  m.ymax = hi;
  return m;
}

double MapMinMax::gain(int i) const {
  const double g = (ymax - ymin) / (xmax[i] - xmin[i]);
  return std::isfinite(g) ? g : 1.0;  // mapminmax.m: constant rows keep gain 1
}

void MapMinMax::apply(std::span<const double> x, std::span<double> y) const {
  for (int i = 0; i < size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    y[k] = (x[k] - xmin[i]) * gain(i) + ymin;
  }
}

void MapMinMax::reverse(std::span<const double> y, std::span<double> x) const {
  for (int i = 0; i < size(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    x[k] = (y[k] - ymin) / gain(i) + xmin[i];
  }
}

// ---------------------------------------------------------------------------------------------
// Mlp

int Mlp::widest() const {
  int w = inputs();
  for (const auto& l : layers) w = std::max(w, static_cast<int>(l.W.rows()));
  return w;
}

int Mlp::parameter_count() const {
  int n = 0;
  for (const auto& l : layers) n += static_cast<int>(l.W.size() + l.b.size());
  return n;
}

void Mlp::get_parameters(Eigen::Ref<Eigen::VectorXd> theta) const {
  Eigen::Index o = 0;
  for (const auto& l : layers) {
    theta.segment(o, l.W.size()) = l.W.reshaped();
    o += l.W.size();
    theta.segment(o, l.b.size()) = l.b;
    o += l.b.size();
  }
}

void Mlp::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& theta) {
  Eigen::Index o = 0;
  for (auto& l : layers) {
    l.W.reshaped() = theta.segment(o, l.W.size());
    o += l.W.size();
    l.b = theta.segment(o, l.b.size());
    o += l.b.size();
  }
}

std::string Mlp::check() const {
  if (layers.empty()) return "the network has no layers";
  Eigen::Index prev = layers.front().W.cols();
  if (prev < 1) return "layer 1 has a weight matrix W with no columns";
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const auto& l = layers[i];
    const std::string name = "layer " + std::to_string(i + 1);
    if (l.W.rows() < 1) return name + " has a weight matrix W with no rows";
    if (l.W.cols() != prev)
      return name + ": W has " + std::to_string(l.W.cols()) + " columns; expected " + std::to_string(prev) +
             " (one per output of the " + (i == 0 ? std::string("network input") : "previous layer") + ")";
    if (l.b.size() != l.W.rows())
      return name + ": b has " + std::to_string(l.b.size()) + " elements; expected " + std::to_string(l.W.rows()) +
             " (one per row of W)";
    prev = l.W.rows();
  }
  if (input_map && input_map->size() != inputs())
    return "input normalization has " + std::to_string(input_map->size()) + " rows; expected " +
           std::to_string(inputs()) + " (the network's inputs)";
  if (output_map && output_map->size() != outputs())
    return "output normalization has " + std::to_string(output_map->size()) + " rows; expected " +
           std::to_string(outputs()) + " (the network's outputs)";
  return {};
}

void Mlp::forward(std::span<const double> x, std::span<double> y, std::span<double> work) const {
  const auto w = static_cast<std::size_t>(widest());
  double* a = work.data();
  double* n = work.data() + w;
  const auto r = static_cast<std::size_t>(inputs());
  if (input_map) {
    input_map->apply(x.first(r), std::span<double>(a, r));
  } else {
    std::copy_n(x.data(), r, a);
  }
  Eigen::Index width = static_cast<Eigen::Index>(r);
  for (const auto& l : layers) {
    Eigen::Map<const Eigen::VectorXd> in(a, width);
    Eigen::Map<Eigen::VectorXd> out(n, l.W.rows());
    // seed 000 eq (32): neuron_i = sum_j W_ij O_j + Wb_i; written into preallocated memory
    // (noalias: Eigen evaluates the product straight into `out`, no temporary).
    out.noalias() = l.W * in;
    out += l.b;
    for (Eigen::Index i = 0; i < out.size(); ++i) out[i] = activate(l.f, out[i]);
    width = l.W.rows();
    std::swap(a, n);
  }
  const auto s = static_cast<std::size_t>(width);
  if (output_map) {
    output_map->reverse(std::span<const double>(a, s), y.first(s));
  } else {
    std::copy_n(a, s, y.data());
  }
}

Eigen::VectorXd Mlp::operator()(const Eigen::VectorXd& x) const {
  Eigen::VectorXd y(outputs());
  std::vector<double> work(static_cast<std::size_t>(work_size()));
  forward(std::span<const double>(x.data(), static_cast<std::size_t>(x.size())),
          std::span<double>(y.data(), static_cast<std::size_t>(y.size())), work);
  return y;
}

// ---------------------------------------------------------------------------------------------
// Reading from a data tree

namespace {

struct Reader {
  Diagnostics& diag;
  const std::string& what;

  void err(const SourceMark& m, const std::string& msg) { diag.error(m, what + ": " + msg); }

  bool number(const Node& n, double& v, const std::string& name) {
    if (!n.is_scalar() || !n.as_double(v)) {
      err(n.mark(), name + ": expected a number, found " +
                        (n.is_scalar() ? "'" + n.text() + "'" : std::string("a ") + n.kind_name()));
      return false;
    }
    if (!std::isfinite(v)) {
      err(n.mark(), name + ": expected a finite number, found '" + n.text() + "'");
      return false;
    }
    return true;
  }

  bool vector(const Node& n, Eigen::VectorXd& v, const std::string& name) {
    if (n.is_scalar()) {  // one number = vector of one, as for vector parameters
      v.resize(1);
      return number(n, v[0], name);
    }
    if (!n.is_list()) {
      err(n.mark(), name + ": expected a list of numbers, found a " + std::string(n.kind_name()));
      return false;
    }
    v.resize(static_cast<Eigen::Index>(n.items().size()));
    bool ok = true;
    for (std::size_t i = 0; i < n.items().size(); ++i)
      ok = number(n.items()[i], v[static_cast<Eigen::Index>(i)], name + "[" + std::to_string(i) + "]") && ok;
    return ok;
  }

  // A list of rows; a flat list of numbers is one row (as matrix parameters take it).
  bool matrix(const Node& n, Eigen::MatrixXd& m, const std::string& name) {
    if (!n.is_list() || n.items().empty()) {
      err(n.mark(), name + ": expected a matrix (a list of rows of numbers), found " +
                        (n.is_list() ? std::string("an empty list") : std::string("a ") + n.kind_name()));
      return false;
    }
    const bool flat = !n.items().front().is_list();
    if (flat) {
      Eigen::VectorXd row;
      if (!vector(n, row, name)) return false;
      m = row.transpose();
      return true;
    }
    const auto rows = static_cast<Eigen::Index>(n.items().size());
    const auto cols = static_cast<Eigen::Index>(n.items().front().items().size());
    m.resize(rows, cols);
    bool ok = true;
    for (Eigen::Index r = 0; r < rows; ++r) {
      const Node& row = n.items()[static_cast<std::size_t>(r)];
      const std::string rn = name + " row " + std::to_string(r + 1);
      if (!row.is_list()) {
        err(row.mark(), rn + ": expected a list of numbers, found a " + std::string(row.kind_name()));
        ok = false;
        continue;
      }
      if (static_cast<Eigen::Index>(row.items().size()) != cols) {
        err(row.mark(), rn + " has " + std::to_string(row.items().size()) + " numbers; expected " +
                            std::to_string(cols) + " like row 1");
        ok = false;
        continue;
      }
      for (Eigen::Index c = 0; c < cols; ++c)
        ok = number(row.items()[static_cast<std::size_t>(c)], m(r, c), rn + "[" + std::to_string(c) + "]") && ok;
    }
    return ok;
  }

  bool activation(const Node& n, Activation& f, const std::string& name) {
    if (!n.is_scalar() || !parse_activation(n.text(), f)) {
      const std::string found = n.is_scalar() ? "'" + n.text() + "'" : std::string("a ") + n.kind_name();
      std::string msg = name + ": unknown activation " + found + "; expected " + quoted_list(activation_names());
      if (n.is_scalar()) {
        const std::string s = closest_match(n.text(), activation_names());
        if (!s.empty()) msg += " (did you mean '" + s + "'?)";
      }
      err(n.mark(), msg);
      return false;
    }
    return true;
  }

  bool keys(const Node& n, const std::vector<std::string>& allowed, const std::string& name) {
    bool ok = true;
    for (const auto& e : n.entries()) {
      if (std::find(allowed.begin(), allowed.end(), e.key) == allowed.end()) {
        std::string msg = name + ": unknown key '" + e.key + "'; expected " + quoted_list(allowed, " and ");
        const std::string s = closest_match(e.key, allowed);
        if (!s.empty()) msg += " (did you mean '" + s + "'?)";
        err(e.key_mark, msg);
        ok = false;
      }
    }
    return ok;
  }

  bool layer(const Node& n, Layer& l, const std::string& name) {
    if (n.is_list()) {  // [activation, W, b]
      if (n.items().size() != 3) {
        err(n.mark(), name + ": a layer written as a list needs [activation, W, b]; found " +
                          std::to_string(n.items().size()) + " items");
        return false;
      }
      bool ok = activation(n.items()[0], l.f, name + " activation");
      ok = matrix(n.items()[1], l.W, name + " W") && ok;
      ok = vector(n.items()[2], l.b, name + " b") && ok;
      return ok;
    }
    if (!n.is_map()) {
      err(n.mark(), name + ": expected a mapping {activation, W, b}, found a " + std::string(n.kind_name()));
      return false;
    }
    bool ok = keys(n, {"activation", "W", "b"}, name);
    const Node* a = n.find("activation");
    const Node* w = n.find("W");
    const Node* b = n.find("b");
    if (!a || !w || !b) {
      std::vector<std::string> missing;
      if (!a) missing.push_back("activation");
      if (!w) missing.push_back("W");
      if (!b) missing.push_back("b");
      err(n.mark(), name + ": missing " + quoted_list(missing, " and ") + "; a layer needs activation, W and b");
      return false;
    }
    ok = activation(*a, l.f, name + " activation") && ok;
    ok = matrix(*w, l.W, name + " W") && ok;
    ok = vector(*b, l.b, name + " b") && ok;
    return ok;
  }

  bool map(const Node& n, MapMinMax& m, const std::string& name) {
    if (!n.is_map()) {
      err(n.mark(), name + ": expected a mapping {xmin, xmax, ymin, ymax}, found a " + std::string(n.kind_name()));
      return false;
    }
    bool ok = keys(n, {"xmin", "xmax", "ymin", "ymax"}, name);
    const Node* lo = n.find("xmin");
    const Node* hi = n.find("xmax");
    if (!lo || !hi) {
      err(n.mark(), name + ": needs xmin and xmax (the per-input range, as MATLAB's mapminmax settings)");
      return false;
    }
    ok = vector(*lo, m.xmin, name + " xmin") && ok;
    ok = vector(*hi, m.xmax, name + " xmax") && ok;
    if (const Node* y = n.find("ymin")) ok = number(*y, m.ymin, name + " ymin") && ok;
    if (const Node* y = n.find("ymax")) ok = number(*y, m.ymax, name + " ymax") && ok;
    if (!ok) return false;
    if (m.xmin.size() != m.xmax.size()) {
      err(n.mark(), name + ": xmin has " + std::to_string(m.xmin.size()) + " elements and xmax " +
                        std::to_string(m.xmax.size()) + "; expected the same number");
      return false;
    }
    for (Eigen::Index i = 0; i < m.xmin.size(); ++i) {
      if (m.xmax[i] < m.xmin[i]) {
        err(hi->mark(), name + ": xmax[" + std::to_string(i) + "] is below xmin[" + std::to_string(i) +
                            "]; expected xmin <= xmax");
        ok = false;
      }
    }
    if (!(m.ymax > m.ymin)) {
      err(n.mark(), name + ": ymax must be greater than ymin (MATLAB's default range is -1..1)");
      ok = false;
    }
    return ok;
  }
};

}  // namespace

bool read_mlp(const Node& tree, Mlp& out, Diagnostics& diag, const std::string& what) {
  Reader rd{diag, what};
  out = Mlp();
  const Node* layers = nullptr;
  bool ok = true;
  if (tree.is_list()) {
    layers = &tree;
  } else if (tree.is_map()) {
    ok = rd.keys(tree, {"layers", "input", "output"}, "network");
    layers = tree.find("layers");
    if (!layers) {
      rd.err(tree.mark(), "network: missing 'layers'; expected a list of layers {activation, W, b}");
      return false;
    }
    if (const Node* in = tree.find("input")) {
      MapMinMax m;
      if (rd.map(*in, m, "input normalization")) out.input_map = std::move(m);
      else ok = false;
    }
    if (const Node* o = tree.find("output")) {
      MapMinMax m;
      if (rd.map(*o, m, "output normalization")) out.output_map = std::move(m);
      else ok = false;
    }
  } else {
    rd.err(tree.mark(), std::string("expected a network: a mapping {layers, input, output} or a list of layers, found a ") +
                            tree.kind_name());
    return false;
  }
  if (!layers->is_list() || layers->items().empty()) {
    rd.err(layers->mark(), "'layers' must be a non-empty list of layers {activation, W, b}");
    return false;
  }
  for (std::size_t i = 0; i < layers->items().size(); ++i) {
    Layer l;
    if (rd.layer(layers->items()[i], l, "layer " + std::to_string(i + 1))) out.layers.push_back(std::move(l));
    else ok = false;
  }
  if (!ok) return false;
  const std::string bad = out.check();
  if (!bad.empty()) {
    rd.err(layers->mark(), bad);
    return false;
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace {

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string row(const Eigen::VectorXd& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

void write_map(std::ostringstream& o, const char* key, const MapMinMax& m) {
  o << key << ":\n"
    << "  xmin: " << row(m.xmin) << "\n"
    << "  xmax: " << row(m.xmax) << "\n"
    << "  ymin: " << num(m.ymin) << "\n"
    << "  ymax: " << num(m.ymax) << "\n";
}

}  // namespace

std::string mlp_to_yaml(const Mlp& net, const std::vector<std::string>& header) {
  std::ostringstream o;
  for (const auto& h : header) o << "# " << h << "\n";
  if (net.input_map) write_map(o, "input", *net.input_map);
  if (net.output_map) write_map(o, "output", *net.output_map);
  o << "layers:\n";
  for (const auto& l : net.layers) {
    o << "  - activation: " << activation_name(l.f) << "\n"
      << "    W:\n";
    for (Eigen::Index r = 0; r < l.W.rows(); ++r) o << "      - " << row(l.W.row(r).transpose()) << "\n";
    o << "    b: " << row(l.b) << "\n";
  }
  return o.str();
}

}  // namespace plcrt::nn
