#include "excitation/coefficients_file.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ident/support/error.h"
#include "ident/support/internal/input_file.h"

namespace ident {
namespace {

std::string Describe(const nlohmann::json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(value.type_name()) + " " + text;
}

double Number(const std::string& path,
              const std::string& field,
              const nlohmann::json& value) {
  IDENT_THROW_UNLESS(value.is_number(),
                     path,
                     ": ",
                     field,
                     ": expected a number, got ",
                     Describe(value));
  const double x = value.get<double>();
  IDENT_THROW_UNLESS(std::isfinite(x),
                     path,
                     ": ",
                     field,
                     ": expected a finite number, got ",
                     x);
  return x;
}

Eigen::VectorXd Vector(const std::string& path,
                       const std::string& field,
                       const nlohmann::json& value,
                       int size) {
  IDENT_THROW_UNLESS(value.is_array() && int(value.size()) == size,
                     path,
                     ": ",
                     field,
                     ": expected an array of ",
                     size,
                     " numbers, got ",
                     Describe(value));
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) {
    v(i) = Number(path, field + "[" + std::to_string(i) + "]", value[i]);
  }
  return v;
}

}  // namespace

FourierTrajectory ReadFourierCoefficients(const std::string& path,
                                          int num_joints) {
  const std::string text = ReadSmallFile(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    internal::ThrowInputError(internal::StrCat(
        path, ": expected JSON, got a syntax error at byte ", e.byte));
  } catch (const nlohmann::json::exception& e) {
    // e.g. out_of_range for a number that overflows a double.
    const std::string what = e.what();
    internal::ThrowInputError(
        internal::StrCat(path,
                         ": expected JSON numbers, got ",
                         what.substr(what.find(']') + 2)));
  }
  IDENT_THROW_UNLESS(j.is_object(),
                     path,
                     ": expected a JSON object of coefficients, got ",
                     Describe(j));
  for (const char* field : {"omega_f", "q0", "a", "b"}) {
    IDENT_THROW_UNLESS(
        j.contains(field), path, ": ", field, ": expected the field, missing");
  }
  FourierTrajectory tr;
  tr.omega_f = Number(path, "omega_f", j["omega_f"]);
  IDENT_THROW_UNLESS(tr.omega_f > 0,
                     path,
                     ": omega_f: expected a positive frequency, got ",
                     tr.omega_f);
  tr.q0 = Vector(path, "q0", j["q0"], num_joints);
  const nlohmann::json& a = j["a"];
  IDENT_THROW_UNLESS(a.is_array() && !a.empty() && a[0].is_array(),
                     path,
                     ": a: expected ",
                     num_joints,
                     " rows of coefficients, got ",
                     Describe(a));
  const int harmonics = static_cast<int>(a[0].size());
  IDENT_THROW_UNLESS(
      harmonics >= 1, path, ": a[0]: expected at least one harmonic, got none");
  tr.a.resize(num_joints, harmonics);
  tr.b.resize(num_joints, harmonics);
  for (const char* field : {"a", "b"}) {
    const nlohmann::json& rows = j[field];
    IDENT_THROW_UNLESS(rows.is_array() && int(rows.size()) == num_joints,
                       path,
                       ": ",
                       field,
                       ": expected ",
                       num_joints,
                       " rows (one per joint), got ",
                       Describe(rows));
    Eigen::MatrixXd& m = field[0] == 'a' ? tr.a : tr.b;
    for (int i = 0; i < num_joints; ++i) {
      m.row(i) = Vector(path,
                        std::string(field) + "[" + std::to_string(i) + "]",
                        rows[i],
                        harmonics)
                     .transpose();
    }
  }
  return tr;
}

}  // namespace ident
