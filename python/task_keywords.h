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

// What a keyword's value must be, in the caller's words.
template <typename T>
struct KeywordType {
  static constexpr const char* kWords = "a value of another type";
};
template <> struct KeywordType<bool> {
  static constexpr const char* kWords = "True or False";
};
template <> struct KeywordType<double> {
  static constexpr const char* kWords = "a number";
};
template <> struct KeywordType<int> {
  static constexpr const char* kWords = "a whole number";
};
template <> struct KeywordType<unsigned> {
  static constexpr const char* kWords = "a whole number >= 0";
};
template <> struct KeywordType<std::string> {
  static constexpr const char* kWords = "a string";
};
template <> struct KeywordType<std::vector<double>> {
  static constexpr const char* kWords = "a number or a list of numbers";
};
template <> struct KeywordType<std::vector<std::string>> {
  static constexpr const char* kWords = "a string or a list of strings";
};

template <typename T>
struct IsVector : std::false_type {};
template <typename E>
struct IsVector<std::vector<E>> : std::true_type {};

// The value as T; for a list keyword, one value is a list of one (as one
// value after the CLI's option).
template <typename T>
T CastKeyword(const py::handle& value) {
  if constexpr (IsVector<T>::value) {
    using Element = typename T::value_type;
    const bool sequence =
        py::isinstance<py::sequence>(value) && !py::isinstance<py::str>(value);
    if (!sequence) return T{value.template cast<Element>()};
  }
  return value.template cast<T>();
}

template <typename Options, typename T>
KeywordSetter<Options> Keyword(T& (*field)(Options&),
                               Bound bound = Bound::kNone) {
  return [field, bound](const std::string& name, const py::handle& value,
                        Options* options) {
    T v;
    try {
      v = CastKeyword<T>(value);
    } catch (const py::cast_error&) {
      internal::ThrowInputError(internal::StrCat(
          name, ": expected ", KeywordType<T>::kWords, ", got ",
          py::str(value).cast<std::string>(), " (",
          py::str(py::type::of(value).attr("__name__")).cast<std::string>(),
          ")"));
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
