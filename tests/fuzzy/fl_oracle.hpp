#pragma once
// fuzzylite 6.0 as the test oracle: builds an fl::Engine equivalent to a FisSpec (MATLAB term
// parameters mapped to fuzzylite's order).
#include <fl/Headers.h>

#include <memory>
#include <stdexcept>

#include "plcrt/blocks/fuzzy/fis.hpp"
#include "plcrt/blocks/fuzzy/fis_io.hpp"

namespace oracle {
using namespace plcrt::fuzzy;

inline fl::Term* fl_term(const Term& t, fl::Engine* e) {
  const auto& p = t.params;
  switch (t.type) {
    case MfType::Trimf: return new fl::Triangle(t.name, p[0], p[1], p[2]);
    case MfType::Trapmf: return new fl::Trapezoid(t.name, p[0], p[1], p[2], p[3]);
    case MfType::Gaussmf: return new fl::Gaussian(t.name, p[1], p[0]);
    case MfType::Gauss2mf: return new fl::GaussianProduct(t.name, p[1], p[0], p[3], p[2]);
    case MfType::Gbellmf: return new fl::Bell(t.name, p[2], p[0], p[1]);
    case MfType::Sigmf: return new fl::Sigmoid(t.name, p[1], p[0]);
    case MfType::Dsigmf: return new fl::SigmoidDifference(t.name, p[1], p[0], p[2], p[3]);
    case MfType::Psigmf: return new fl::SigmoidProduct(t.name, p[1], p[0], p[2], p[3]);
    // SShape / ZShape are smf.m / zmf.m (fl/term/SShape.h: 2 ((x - s)/(e - s))^2 up to the
    // midpoint, 1 - 2 ((x - e)/(e - s))^2 above it) for s < e; fuzzylite's PiShape is another
    // spline, so pimf has no twin.
    case MfType::Smf: return new fl::SShape(t.name, p[0], p[1]);
    case MfType::Zmf: return new fl::ZShape(t.name, p[0], p[1]);
    case MfType::Constant: return new fl::Constant(t.name, p[0]);
    case MfType::Linear: return new fl::Linear(t.name, std::vector<fl::scalar>(p.begin(), p.end()), e);
    default: throw std::logic_error("no fuzzylite twin with MATLAB semantics");
  }
}

inline std::unique_ptr<fl::Engine> fl_engine(const FisSpec& f, int resolution) {
  // fuzzylite treats activation degrees below its machine epsilon (default 1e-6) as "not fired";
  // MATLAB has no such threshold, so make it negligible.
  fl::fuzzylite::setMachEps(1e-14);
  auto e = std::make_unique<fl::Engine>();
  for (const auto& v : f.inputs) {
    auto* iv = new fl::InputVariable(v.name, v.lo, v.hi);
    for (const auto& t : v.terms) iv->addTerm(fl_term(t, e.get()));
    e->addInputVariable(iv);
  }
  for (const auto& v : f.outputs) {
    auto* ov = new fl::OutputVariable(v.name, v.lo, v.hi);
    ov->setDefaultValue(fl::nan);
    ov->setLockValueInRange(false);
    for (const auto& t : v.terms) ov->addTerm(fl_term(t, e.get()));
    if (f.type == FisType::Mamdani) {
      switch (f.agg_method) {
        case AggMethod::Max: ov->setAggregation(new fl::Maximum); break;
        case AggMethod::Sum: ov->setAggregation(new fl::UnboundedSum); break;
        case AggMethod::Probor: ov->setAggregation(new fl::AlgebraicSum); break;
      }
      switch (f.defuzz) {
        case Defuzz::Centroid: ov->setDefuzzifier(new fl::Centroid(resolution)); break;
        case Defuzz::Bisector: ov->setDefuzzifier(new fl::Bisector(resolution)); break;
        default: throw std::logic_error("defuzzifier semantics differ from MATLAB");
      }
    } else {
      ov->setAggregation(fl::null);
      ov->setDefuzzifier(f.defuzz == Defuzz::Wtaver ? static_cast<fl::Defuzzifier*>(new fl::WeightedAverage)
                                                    : new fl::WeightedSum);
    }
    e->addOutputVariable(ov);
  }
  auto* rb = new fl::RuleBlock;
  rb->setConjunction(f.and_method == AndMethod::Min ? static_cast<fl::TNorm*>(new fl::Minimum) : new fl::AlgebraicProduct);
  rb->setDisjunction(f.or_method == OrMethod::Max ? static_cast<fl::SNorm*>(new fl::Maximum) : new fl::AlgebraicSum);
  rb->setImplication(f.imp_method == ImpMethod::Min ? static_cast<fl::TNorm*>(new fl::Minimum) : new fl::AlgebraicProduct);
  rb->setActivation(new fl::General);
  for (const auto& r : f.rules) rb->addRule(fl::Rule::parse(rule_text(r, f), e.get()));
  e->addRuleBlock(rb);
  return e;
}

inline std::vector<double> fl_eval(fl::Engine& e, const std::vector<double>& in) {
  for (std::size_t i = 0; i < in.size(); ++i) e.getInputVariable(i)->setValue(in[i]);
  e.process();
  std::vector<double> out;
  for (std::size_t o = 0; o < e.numberOfOutputVariables(); ++o) out.push_back(e.getOutputVariable(o)->getValue());
  return out;
}
}  // namespace oracle
