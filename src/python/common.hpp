#pragma once
// What every part of the Python module shares: errors as grainlab.Error (a ValueError) with the
// library's message, JSON records as Python objects, configurations from a file or a dict, and
// long C++ work run with the GIL released and Ctrl-C turned into the library's stop flag.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "config/config.hpp"
#include "core/expected.hpp"
#include "core/vec3.hpp"

namespace grainlab::python {

namespace py = pybind11;

/// Thrown with a library error's message; registered as grainlab.Error (a subclass of
/// ValueError), so a script sees exactly the text the CLI prints after "grainlab CMD: ".
struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The value of an Expected, or grainlab.Error with its message.
template <class T>
T take(Expected<T>&& e) {
  if (!e) throw Error(e.error().message);
  return std::move(e).value();
}
inline void take(Expected<void>&& e) {
  if (!e) throw Error(e.error().message);
}

/// A JSON record (summary.json, specimen.json, ...) as the Python objects json.loads gives
/// (dict, list, float, int, str, bool, None; NaN is written as null, as in the files).
py::object to_python(const nlohmann::json& j);

/// A path argument: str or os.PathLike.
std::filesystem::path as_path(const py::handle& h);

/// A configuration from a TOML file (str or os.PathLike) or from a dict with the file's keys
/// (nested dicts are tables), then the "key=value" overrides. A dict's values are set one by
/// one (config::Config::set), each naming its place, dict['tests']['t1']['loading'], as its
/// origin: the readers' messages then name the key as a file's name FILE:LINE. `file` gets the
/// file's path (empty for a dict).
config::Config config_from(const py::handle& source, const std::vector<std::string>& overrides,
                           const std::string& dict_name, std::filesystem::path* file = nullptr);

/// numpy arrays (copies) of vectors: (n,) for doubles, (n, 3) for Vec3, (3, 3) for a Mat3.
py::array_t<double> array_of(const std::vector<double>& v);
py::array_t<double> array_of(const std::vector<Vec3>& v);
py::array_t<double> array_of(const Vec3& v);
py::array_t<double> array_of(const Mat3& m);

/// Runs work(stop) in a worker thread with the GIL released, while this thread wakes every
/// 100 ms, takes the GIL and runs Python's signal handlers (PyErr_CheckSignals). On Ctrl-C
/// (KeyboardInterrupt, or any exception a handler raises) it sets `stop`, which the library's
/// runners check between chunks of steps (they write their checkpoint and return), waits for the
/// worker and re-raises the exception. Why a worker: the library's loops never return to Python,
/// so the calling thread must stay free to see the signal. Exceptions of the work propagate.
template <class F>
auto run_interruptible(F&& work) {
  using R = decltype(work(static_cast<const std::atomic<bool>*>(nullptr)));
  std::atomic<bool> stop{false};
  std::optional<R> result;
  std::exception_ptr failure;
  std::mutex m;
  std::condition_variable cv;
  bool done = false;
  PyObject *type = nullptr, *value = nullptr, *trace = nullptr;
  {
    py::gil_scoped_release release;
    std::thread worker([&] {
      try {
        result.emplace(work(&stop));
      } catch (...) {
        failure = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> l(m);
        done = true;
      }
      cv.notify_one();
    });
    std::unique_lock<std::mutex> l(m);
    while (!cv.wait_for(l, std::chrono::milliseconds(100), [&] { return done; })) {
      if (type) continue;  // already asked to stop: wait for the worker
      l.unlock();
      {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) {
          PyErr_Fetch(&type, &value, &trace);
          stop = true;
        }
      }
      l.lock();
    }
    l.unlock();
    worker.join();
  }
  if (type) {
    PyErr_Restore(type, value, trace);
    throw py::error_already_set();
  }
  if (failure) std::rethrow_exception(failure);
  return std::move(*result);
}

/// The most threads (or parallel jobs) accepted: 4 × this machine's cores, the CLI's bound
/// (cli::max_threads): more only oversubscribes, and a huge count makes the OpenMP runtime fail.
int max_threads();
/// `value` if in [lo, max_threads()], else grainlab.Error "NAME: expected an integer in [lo, max], got value".
int checked_threads(const char* name, long long value, int lo);

/// Progress lines of a run: `progress` True prints them on stderr (as the CLI does), a callable
/// is called with each line (under the GIL), False/None prints nothing.
std::function<void(const std::string&)> progress_sink(const py::object& progress);

// One binding function per area (one .cpp each).
void bind_study(py::module_& m);
void bind_specimen(py::module_& m);
void bind_world(py::module_& m);
void bind_analysis(py::module_& m);
void bind_grading(py::module_& m);
void bind_shape(py::module_& m);

}  // namespace grainlab::python
