#include "jamflow/model/fit_json.hpp"

#include <cmath>
#include <istream>
#include <stdexcept>

#include <fmt/format.h>

#include "jamflow/input_error.hpp"

namespace jamflow::model {
namespace {

using nlohmann::json;

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Messages without the file name: fit_report_from_json prefixes it.
const json& member(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) {
    throw InputError(fmt::format("key '{}{}' missing", where, key));
  }
  return j.at(key);
}

double number(const json& j, const char* key, const std::string& where) {
  const json& v = member(j, key, where);
  if (!v.is_number()) {
    throw InputError(fmt::format("key '{}{}' must be a number", where, key));
  }
  return v.get<double>();
}

std::string text(const json& j, const char* key, const std::string& where) {
  const json& v = member(j, key, where);
  if (!v.is_string()) throw InputError(fmt::format("key '{}{}' must be a string", where, key));
  return v.get<std::string>();
}

bool boolean(const json& j, const char* key, const std::string& where) {
  const json& v = member(j, key, where);
  if (!v.is_boolean()) throw InputError(fmt::format("key '{}{}' must be true or false", where, key));
  return v.get<bool>();
}

Param param(const json& j, const char* key, const std::string& where) {
  const json& p = member(j, key, where);
  const std::string inner = where + key + ".";
  Param out;
  out.value = number(p, "value", inner);
  out.stderr_ = p.contains("stderr") && p.at("stderr").is_number() ? p.at("stderr").get<double>() : 0.0;
  return out;
}

json limit_to_json(const JammingLimitFit& limit) {
  return json{{"phi_J", to_json(limit.phi_J)},
              {"alpha", to_json(limit.alpha)},
              {"phi", limit.phi},
              {"sigma_hat", limit.sigma_hat},
              {"points", limit.phi.size()},
              {"chi2", limit.chi2},
              {"dof", limit.dof}};
}

json law_to_json(const PhiLaw& law) {
  json j{{"form", to_string(law.form)}, {"phi", law.phi}, {"values", law.values}};
  if (law.form == PhiInterpolation::divergence) {
    j["c"] = to_json(law.c);
    j["phi_div"] = to_json(law.phi_div);
    j["p"] = to_json(law.p);
  }
  return j;
}

}  // namespace

json to_json(const Param& p) { return json{{"value", number_or_null(p.value)}, {"stderr", number_or_null(p.stderr_)}}; }

json to_json(const FitReport& report) {
  json j;
  j["units"] = {{"stress", "sigma_hat = (sigma/sigma0)/(1 + F_A)"}, {"rate", "rate_hat = sigma_hat/eta_r"}};
  j["options"] = {{"f_form", to_string(report.options.f_form)},
                  {"procedure", to_string(report.options.procedure)},
                  {"limit_stress_ratio", report.options.limit_stress_ratio},
                  {"free_n", report.options.free_n},
                  {"n", report.options.n},
                  {"include_frictional_in_hb_fit", report.options.include_frictional_in_hb_fit},
                  {"interpolation", to_string(report.options.interpolation)}};
  if (report.frictional) {
    const FrictionalFit& fr = *report.frictional;
    json f{{"form", to_string(fr.f.form)},
           {"sigma_star", to_json(fr.f.sigma_star)},
           {"points", fr.f.points},
           {"chi2", fr.f.chi2},
           {"dof", fr.f.dof}};
    if (fr.f.form == FrictionForm::stretched) f["beta"] = to_json(fr.f.beta);
    // What f was fitted to: the measured contact fraction, or eta_r (docs/model.md, section 2).
    f["fitted_to"] = fr.procedure == FrictionalProcedure::singh2018 ? "eta_r" : "frictional_fraction";
    j["frictional"] = {{"phi_J_0", to_json(fr.phi_J0)},
                       {"phi_J_mu", to_json(fr.phi_Jmu)},
                       {"alpha_0", to_json(fr.alpha0)},
                       {"alpha_mu", to_json(fr.alpha_mu)},
                       {"f", f},
                       {"points", fr.points},
                       {"chi2", fr.chi2},
                       {"dof", fr.dof},
                       {"procedure", to_string(fr.procedure)}};
    if (fr.frictionless_limit && fr.frictional_limit) {
      j["frictional"]["limits"] = {{"frictionless", limit_to_json(*fr.frictionless_limit)},
                                   {"frictional", limit_to_json(*fr.frictional_limit)}};
    }
  } else {
    j["frictional"] = nullptr;
  }
  j["herschel_bulkley"] = json::array();
  for (const HerschelBulkleyFit& hb : report.herschel_bulkley) {
    j["herschel_bulkley"].push_back({{"phi", hb.phi},
                                     {"F_A", hb.F_A},
                                     {"sigma_y", to_json(hb.sigma_y)},
                                     {"K", to_json(hb.K)},
                                     {"n", hb.n.value},
                                     {"n_stderr", hb.n.stderr_},
                                     {"n_free", report.options.free_n},
                                     {"points", hb.points},
                                     {"sigma_hat_max", hb.sigma_hat_max},
                                     {"chi2", hb.chi2},
                                     {"dof", hb.dof}});
  }
  j["skipped"] = report.skipped;
  // sigma_y(phi), K(phi) per F_A, for reference (the diagram recomputes them identically).
  j["phi_dependence"] = json::array();
  std::vector<double> attractions;
  for (const auto& hb : report.herschel_bulkley) {
    bool seen = false;
    for (double a : attractions) seen = seen || std::abs(a - hb.F_A) < 1e-9;
    if (!seen) attractions.push_back(hb.F_A);
  }
  if (report.frictional) {
    for (double a : attractions) {
      const AttractionModel m = build_attraction_model(report, a, report.options.interpolation);
      json entry{{"F_A", a}, {"sigma_y", law_to_json(m.sigma_y)}, {"K", law_to_json(m.K)}};
      if (!m.note.empty()) entry["note"] = m.note;
      j["phi_dependence"].push_back(entry);
    }
  }
  return j;
}

namespace {

FitOptions read_options(const json& j) {
  FitOptions options;
  if (!j.is_object() || !j.contains("options")) return options;
  const json& o = j.at("options");
  const std::string where = "options.";
  if (!o.is_object()) throw InputError("key 'options' must be an object");
  if (o.contains("f_form")) options.f_form = friction_form_from_string(text(o, "f_form", where));
  // Absent in fit.json written before the singh2018 procedure existed: jamflow.
  if (o.contains("procedure")) options.procedure = frictional_procedure_from_string(text(o, "procedure", where));
  if (o.contains("limit_stress_ratio")) options.limit_stress_ratio = number(o, "limit_stress_ratio", where);
  if (o.contains("free_n")) options.free_n = boolean(o, "free_n", where);
  if (o.contains("n")) options.n = number(o, "n", where);
  if (o.contains("interpolation"))
    options.interpolation = phi_interpolation_from_string(text(o, "interpolation", where));
  return options;
}

FrictionalFit read_frictional(const json& fr) {
  FrictionalFit fit;
  fit.phi_J0 = param(fr, "phi_J_0", "frictional.");
  fit.phi_Jmu = param(fr, "phi_J_mu", "frictional.");
  fit.alpha0 = param(fr, "alpha_0", "frictional.");
  fit.alpha_mu = param(fr, "alpha_mu", "frictional.");
  if (fr.contains("procedure")) fit.procedure = frictional_procedure_from_string(text(fr, "procedure", "frictional."));
  const json& f = member(fr, "f", "frictional.");
  fit.f.form = friction_form_from_string(text(f, "form", "frictional.f."));
  fit.f.sigma_star = param(f, "sigma_star", "frictional.f.");
  if (fit.f.form == FrictionForm::stretched) fit.f.beta = param(f, "beta", "frictional.f.");
  fit.model().validate();
  return fit;
}

HerschelBulkleyFit read_herschel_bulkley(const json& entry, const std::string& where) {
  HerschelBulkleyFit hb;
  hb.phi = number(entry, "phi", where);
  hb.F_A = number(entry, "F_A", where);
  hb.sigma_y = param(entry, "sigma_y", where);
  hb.K = param(entry, "K", where);
  hb.n.value = number(entry, "n", where);
  hb.model().validate();
  return hb;
}

FitReport read_report(const json& j) {
  FitReport report;
  report.options = read_options(j);
  const json& fr = member(j, "frictional", "");
  if (!fr.is_null()) report.frictional = read_frictional(fr);
  const json& list = member(j, "herschel_bulkley", "");
  if (!list.is_array()) throw InputError("'herschel_bulkley' must be an array");
  for (std::size_t i = 0; i < list.size(); ++i)
    report.herschel_bulkley.push_back(read_herschel_bulkley(list[i], fmt::format("herschel_bulkley[{}].", i)));
  return report;
}

}  // namespace

FitReport fit_report_from_json(const json& j, const std::string& source) {
  // Every way a fit.json can be wrong (a missing key, a wrong type, a value the model
  // refuses) is bad input, reported as one line naming the file.
  try {
    return read_report(j);
  } catch (const InputError& e) {
    throw InputError(source + ": " + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(source + ": " + e.what());
  } catch (const json::exception& e) {
    throw InputError(source + ": " + e.what());
  }
}

FitReport read_fit_json(std::istream& in, const std::string& source) {
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InputError(source + ": invalid JSON: " + e.what());
  }
  return fit_report_from_json(j, source);
}

}  // namespace jamflow::model
