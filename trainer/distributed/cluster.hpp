#pragma once
// The process's place in a scale-out job: one process (the default), or one rank of an
// MPI job started by mpirun or srun. Rank 0 (the coordinator) runs the command: it owns
// the search, writes every file and prints. Every other rank (a worker) only evaluates
// fitness batches that rank 0 sends it (distributed_engine.hpp) until rank 0 says stop.
//
// MPI is initialised only when the environment shows an MPI launcher
// (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK): a command started without mpirun
// never touches MPI, and a build without MPI (FUZZYRL_HAVE_MPI unset at configure time)
// is always a single process; start() then refuses a launched job with a clear error
// rather than running N copies of the command side by side.
//
// Messages are byte strings between rank 0 and a worker, in two streams (tags):
// commands (rank 0 -> worker) and replies (worker -> rank 0). send() never blocks: it
// keeps the bytes until the transport has delivered them; try_receive() never blocks.
//
// Thread contract: every call into a Cluster comes from one thread at a time (MPI is
// initialised with MPI_THREAD_SERIALIZED); start() and finish() from main().
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fuzzyrl::trainer::distributed {

enum class Stream : int { kCommand = 1, kReply = 2 };

struct Message {
  int source = 0;
  std::vector<unsigned char> bytes;
};

// What moves the bytes (MPI in mpi_transport.cpp).
class Transport {
 public:
  virtual ~Transport() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual int local_size() const = 0;  // ranks on this host
  virtual void send(int to, Stream stream, std::vector<unsigned char> bytes) = 0;
  virtual std::optional<Message> try_receive(Stream stream) = 0;
  virtual bool sends_pending() = 0;  // progresses the sends; true while any is undelivered
  [[noreturn]] virtual void abort(int code) = 0;
  virtual void finalize() = 0;
};

class Cluster {
 public:
  // From main(), before anything else: joins the MPI job if launched by one. Throws
  // std::runtime_error when launched by mpirun but built without MPI.
  static Cluster& start(int* argc, char*** argv);
  // The started cluster, or a single process when start() was not called (tests,
  // other binaries).
  static Cluster& get();

  int rank() const { return transport_ ? transport_->rank() : 0; }
  int size() const { return transport_ ? transport_->size() : 1; }
  // Ranks on this host (for the default thread count: the host's cores shared out).
  int local_size() const { return transport_ ? transport_->local_size() : 1; }
  bool coordinator() const { return rank() == 0; }

  void send(int to, Stream stream, std::vector<unsigned char> bytes);
  std::optional<Message> try_receive(Stream stream);
  bool sends_pending() { return transport_ && transport_->sends_pending(); }
  // Ends every rank of the job at once (mpirun / srun kill the others): for a rank
  // that does not answer. A single process exits with `code`.
  [[noreturn]] void abort(int code);

  // Rank 0: tells every worker to stop (waits at most `wait_s` for the messages to
  // leave), then every rank leaves MPI. Idempotent; the destructor calls it.
  void finish(double wait_s = 10.0);

  // Traffic so far (payload bytes), for the communication figures.
  std::uint64_t bytes_sent() const { return bytes_sent_; }
  std::uint64_t bytes_received() const { return bytes_received_; }

  Cluster() = default;
  explicit Cluster(std::unique_ptr<Transport> transport) : transport_(std::move(transport)) {}
  ~Cluster();
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

 private:
  std::unique_ptr<Transport> transport_;
  bool finished_ = false;
  std::uint64_t bytes_sent_ = 0;
  std::uint64_t bytes_received_ = 0;
};

// The first byte of a command: what a worker does with it (distributed_engine.cpp
// adds its own kinds above kStop).
inline constexpr unsigned char kCommandStop = 0;

// Sleeps a little longer each time nothing arrived (50 us up to 1 ms), so a rank that
// waits does not spin a core that its neighbours need.
class Backoff {
 public:
  void idle();
  void reset() { wait_us_ = 0; }

 private:
  int wait_us_ = 0;
};

// Seconds named by the environment variable FUZZYRL_RANK_TIMEOUT (default 120): how
// long rank 0 waits for one worker's answer before it ends the job naming that rank.
double rank_timeout_s();

}  // namespace fuzzyrl::trainer::distributed
