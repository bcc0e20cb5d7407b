#include "python/common.hpp"

#include <algorithm>
#include <cstdio>

#include <fmt/core.h>

namespace grainlab::python {

py::object to_python(const nlohmann::json& j) {
  // Through Python's json module: one conversion, the same objects a script reading the file gets.
  // Looked up at each call (a cached module attribute): a static py::object would be released
  // after the interpreter has finalised.
  return py::module_::import("json").attr("loads")(j.dump());
}

std::filesystem::path as_path(const py::handle& h) {
  return std::filesystem::path(py::str(py::module_::import("os").attr("fspath")(h)).cast<std::string>());
}

namespace {

void set_from_dict(config::Config& c, const py::dict& d, const std::string& prefix, const std::string& origin) {
  for (auto [k, v] : d) {
    if (!py::isinstance<py::str>(k))
      throw Error(fmt::format("{}: keys must be strings, got {}", origin, py::repr(k).cast<std::string>()));
    const std::string key = k.cast<std::string>();
    const std::string dotted = prefix.empty() ? key : prefix + "." + key;
    const std::string here = fmt::format("{}['{}']", origin, key);
    if (py::isinstance<py::dict>(v)) {
      set_from_dict(c, v.cast<py::dict>(), dotted, here);
    } else if (py::isinstance<py::bool_>(v)) {
      c.set(dotted, v.cast<bool>(), here);
    } else if (py::isinstance<py::int_>(v)) {
      c.set(dotted, v.cast<std::int64_t>(), here);
    } else if (py::isinstance<py::float_>(v)) {
      c.set(dotted, v.cast<double>(), here);
    } else if (py::isinstance<py::str>(v)) {
      c.set(dotted, v.cast<std::string>(), here);
    } else if (py::hasattr(v, "__fspath__")) {
      c.set(dotted, as_path(v).string(), here);
    } else if ((py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) && py::len(v) > 0 &&
               std::all_of(py::iter(v), py::iterator::sentinel(), [](py::handle x) { return py::isinstance<py::str>(x); })) {
      std::vector<std::string> xs;  // a list of strings (a sweep's loading = ["CIDC", "CIUC"])
      for (auto x : py::iter(v)) xs.push_back(x.cast<std::string>());
      c.set(dotted, xs, here);
    } else if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::isinstance<py::array>(v)) {
      std::vector<double> xs;
      for (auto x : py::iter(v)) {
        if (py::isinstance<py::bool_>(x) || !(py::isinstance<py::int_>(x) || py::isinstance<py::float_>(x) ||
                                              py::hasattr(x, "__float__")))
          throw Error(fmt::format("{}: {}: expected a list of numbers, got an element {}", here, dotted,
                                  py::repr(x).cast<std::string>()));
        xs.push_back(x.cast<double>());
      }
      c.set(dotted, xs, here);
    } else {
      throw Error(fmt::format("{}: {}: expected a number, string, boolean, list of numbers or of strings, or dict (a table), got {}",
                              here, dotted, py::repr(py::type::of(v)).cast<std::string>()));
    }
  }
}

}  // namespace

config::Config config_from(const py::handle& source, const std::vector<std::string>& overrides,
                           const std::string& dict_name, std::filesystem::path* file) {
  config::Config c = config::Config::empty(dict_name);
  if (py::isinstance<py::dict>(source)) {
    set_from_dict(c, source.cast<py::dict>(), "", dict_name);
    if (file) file->clear();
  } else {
    const std::filesystem::path p = as_path(source);
    c = take(config::Config::load(p));
    if (file) *file = p;
  }
  take(c.apply_overrides(overrides));
  return c;
}

py::array_t<double> array_of(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::array_t<double> array_of(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto r = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) r(static_cast<py::ssize_t>(i), k) = v[i][k];
  return a;
}

py::array_t<double> array_of(const Vec3& v) {
  py::array_t<double> a(3);
  for (int k = 0; k < 3; ++k) a.mutable_data()[k] = v[k];
  return a;
}

py::array_t<double> array_of(const Mat3& m) {
  py::array_t<double> a({3, 3});
  auto r = a.mutable_unchecked<2>();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return a;
}

int max_threads() { return 4 * static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

int checked_threads(const char* name, long long value, int lo) {
  if (value < lo || value > max_threads())
    throw Error(fmt::format("{}: expected an integer in [{}, {}], got {}", name, lo, max_threads(), value));
  return static_cast<int>(value);
}

std::function<void(const std::string&)> progress_sink(const py::object& progress) {
  if (progress.is_none() || (py::isinstance<py::bool_>(progress) && !progress.cast<bool>())) return {};
  if (py::isinstance<py::bool_>(progress))
    return [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); };
  // A callable: called from the worker thread, so it takes the GIL. py::object copies need the
  // GIL too, so the callable is kept in a shared holder released under the GIL.
  auto fn = std::shared_ptr<py::object>(new py::object(progress), [](py::object* o) {
    py::gil_scoped_acquire gil;
    delete o;
  });
  return [fn](const std::string& line) {
    py::gil_scoped_acquire gil;
    try {
      (*fn)(line);
    } catch (py::error_already_set& e) {
      e.discard_as_unraisable("grainlab progress callback");
    }
  };
}

}  // namespace grainlab::python
