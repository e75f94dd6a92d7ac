#pragma once

// A task's options as keywords of the Python module: the CLI's names in
// snake_case, stored into the task's struct (whose defaults are the
// CLI's), with the CLI's check of each value. python/tests/test_ident.py
// checks the names against each executable's --help.
#include <pybind11/pybind11.h>

#include <algorithm>
#include <functional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "ident/support/error.h"
#include "ident/support/internal/nearest_names.h"
#include "tasks/excite_task.h"
#include "tasks/identify_task.h"
#include "tasks/inspect_task.h"
#include "tasks/simulate_task.h"

namespace ident {
namespace python {

namespace py = pybind11;

template <typename Options>
using KeywordSetter = std::function<void(const std::string& name,
                                         const py::handle& value,
                                         Options* options)>;
template <typename Options>
using KeywordTable = std::vector<std::pair<std::string, KeywordSetter<Options>>>;

enum class Bound { kNone, kAtLeastZero, kAboveZero };

template <typename T>
void CheckBound(const std::string& name, const T& value, Bound bound) {
  if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
    IDENT_THROW_UNLESS(bound != Bound::kAtLeastZero || value >= 0,
                       name, ": expected a number >= 0, got ", value);
    IDENT_THROW_UNLESS(bound != Bound::kAboveZero || value > 0,
                       name, ": expected a number > 0, got ", value);
  }
}

template <typename Options, typename T>
KeywordSetter<Options> Keyword(T& (*field)(Options&),
                               Bound bound = Bound::kNone) {
  return [field, bound](const std::string& name, const py::handle& value,
                        Options* options) {
    T v;
    try {
      v = value.template cast<T>();
    } catch (const py::cast_error&) {
      internal::ThrowInputError(internal::StrCat(
          name, ": expected ", py::type_id<T>(), ", got ",
          py::str(value).cast<std::string>()));
    }
    CheckBound(name, v, bound);
    field(*options) = v;
  };
}

// One of a list of words, as the CLI's IsMember.
template <typename Options>
KeywordSetter<Options> Word(std::string& (*field)(Options&),
                            std::vector<std::string> words) {
  return [field, words](const std::string& name, const py::handle& value,
                        Options* options) {
    const std::string v = py::str(value).cast<std::string>();
    if (std::find(words.begin(), words.end(), v) == words.end()) {
      std::string list;
      for (const std::string& w : words) list += (list.empty() ? "" : ", ") + w;
      internal::ThrowInputError(
          internal::StrCat(name, ": expected ", list, ", got ", v));
    }
    field(*options) = v;
  };
}

// Stores the keywords into the options; each one given is recorded by its
// CLI name (a flag set to False counts as not given, as on the command
// line).
template <typename Options>
void ApplyKeywords(const KeywordTable<Options>& table,
                   const py::kwargs& keywords,
                   const char* task,
                   Options* options) {
  for (const auto& [key, value] : keywords) {
    const std::string name = py::str(key).cast<std::string>();
    const auto it = std::find_if(table.begin(), table.end(),
                                 [&](const auto& k) { return k.first == name; });
    if (it == table.end()) {
      std::vector<std::string> names;
      for (const auto& k : table) names.push_back(k.first);
      IDENT_THROW_UNLESS(false, name, ": expected a keyword of ", task,
                         " (ident.", task, "_keywords()), got an unknown one",
                         internal::NearestNames(name, names, 1));
    }
    it->second(name, value, options);
    if (py::isinstance<py::bool_>(value) && !value.template cast<bool>()) {
      continue;
    }
    std::string cli = "--" + name;
    std::replace(cli.begin(), cli.end(), '_', '-');
    options->given.insert(cli);
  }
}

template <typename Options>
std::vector<std::string> KeywordNames(const KeywordTable<Options>& table) {
  std::vector<std::string> names;
  for (const auto& entry : table) names.push_back(entry.first);
  return names;
}

template <typename Options>
std::string KeywordList(const KeywordTable<Options>& table) {
  std::string list;
  for (const auto& entry : table) list += (list.empty() ? "" : ", ") + entry.first;
  return list;
}

/// The keywords of identify, excite, simulate and robot (inspect).
const KeywordTable<IdentifyTaskOptions>& IdentifyKeywords();
const KeywordTable<ExciteTaskOptions>& ExciteKeywords();
const KeywordTable<SimulateTaskOptions>& SimulateKeywords();
const KeywordTable<InspectTaskOptions>& InspectKeywords();

}  // namespace python
}  // namespace ident
