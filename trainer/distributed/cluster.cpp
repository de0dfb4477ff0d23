#include "trainer/distributed/cluster.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

namespace fuzzyrl::trainer::distributed {

#ifdef FUZZYRL_HAVE_MPI
std::unique_ptr<Transport> make_mpi_transport(int* argc, char*** argv);  // mpi_transport.cpp
#endif

namespace {

Cluster*& started() {
  static Cluster* cluster = nullptr;
  return cluster;
}

bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr ||
         std::getenv("PMI_RANK") != nullptr;
}

}  // namespace

Cluster& Cluster::start(int* argc, char*** argv) {
  if (started() != nullptr) return *started();
  static Cluster cluster;
  if (launched_by_mpi()) {
#ifdef FUZZYRL_HAVE_MPI
    cluster.transport_ = make_mpi_transport(argc, argv);
#else
    (void)argc;
    (void)argv;
    throw std::runtime_error(
        "started by an MPI launcher, but this build has no MPI (install libopenmpi-dev and rebuild: tools/setup)");
#endif
  }
  started() = &cluster;
  return cluster;
}

Cluster& Cluster::get() {
  if (started() != nullptr) return *started();
  static Cluster single;
  return single;
}

void Cluster::send(int to, Stream stream, std::vector<unsigned char> bytes) {
  if (!transport_) throw std::logic_error("Cluster::send: a single process has no other rank");
  bytes_sent_ += bytes.size();
  transport_->send(to, stream, std::move(bytes));
}

std::optional<Message> Cluster::try_receive(Stream stream) {
  if (!transport_) return std::nullopt;
  auto m = transport_->try_receive(stream);
  if (m) bytes_received_ += m->bytes.size();
  return m;
}

void Cluster::abort(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  if (transport_) transport_->abort(code);
  std::_Exit(code);
}

void Cluster::finish(double wait_s) {
  if (finished_ || !transport_) return;
  finished_ = true;
  if (coordinator()) {
    for (int r = 1; r < size(); ++r) send(r, Stream::kCommand, {kCommandStop});
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
    Backoff backoff;
    while (transport_->sends_pending()) {
      if (std::chrono::steady_clock::now() > deadline) {
        std::fprintf(stderr, "fuzzyrl: error: a worker rank did not take the stop message within %.0f s\n", wait_s);
        transport_->abort(4);
      }
      backoff.idle();
    }
  }
  transport_->finalize();
}

Cluster::~Cluster() {
  try {
    finish();
  } catch (...) {
    // Leaving anyway: the launcher ends the other ranks.
  }
}

void Backoff::idle() {
  wait_us_ = wait_us_ == 0 ? 50 : std::min(wait_us_ * 2, 1000);
  std::this_thread::sleep_for(std::chrono::microseconds(wait_us_));
}

double rank_timeout_s() {
  const char* v = std::getenv("FUZZYRL_RANK_TIMEOUT");
  if (v == nullptr || *v == '\0') return 120.0;
  char* end = nullptr;
  const double s = std::strtod(v, &end);
  if (end == v || *end != '\0' || !(s > 0)) {
    throw std::runtime_error(std::string("FUZZYRL_RANK_TIMEOUT: '") + v + "' is not a positive number of seconds");
  }
  return s;
}

}  // namespace fuzzyrl::trainer::distributed
