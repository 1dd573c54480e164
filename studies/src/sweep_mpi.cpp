// The sweep over MPI ranks, and the record (de)serialisation its gather uses.
#include <fmt/format.h>

#include <cstdlib>
#include <cstring>
#include <type_traits>

#include "fragkit/error.hpp"
#include "fragkit/studies/sweep.hpp"

#ifdef FRAGKIT_HAVE_MPI
#define OMPI_SKIP_MPICXX 1  // the C API only: no deprecated C++ bindings to link
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace fragkit::sim {

namespace detail {

namespace {

class Out {
 public:
  std::vector<char> bytes;
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(v.size());
    const char* p = reinterpret_cast<const char*>(v.data());
    bytes.insert(bytes.end(), p, p + v.size() * sizeof(T));
  }
};

class In {
 public:
  explicit In(const std::vector<char>& b) : b_(b) {}
  template <class T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(b_.data() + pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
  std::vector<T> get_vec() {
    const auto n = get<std::uint64_t>();
    need(n * sizeof(T));
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  bool done() const { return pos_ == b_.size(); }

 private:
  void need(std::size_t n) const {
    if (pos_ + n > b_.size())
      throw Error::data("fragsim sweep (MPI)",
                        fmt::format("truncated record message ({} bytes)", b_.size()));
  }
  const std::vector<char>& b_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<char> pack_records(const std::vector<ImpactRecord>& records) {
  Out o;
  o.put<std::uint64_t>(records.size());
  for (const auto& r : records) {
    o.put(r.task.id);
    o.put(r.task.name);
    o.put(r.task.velocity);
    o.put(r.task.realization);
    o.put(r.task.seed);
    o.put(r.steps);
    o.put(r.wall_time);
    o.put(r.stop_reason);
    o.put(r.energy_error);
    o.put(r.particles);
    o.put(r.broken);
    o.put(r.healed);
    o.put<std::uint8_t>(r.resumed);
    const auto& f = r.fragments;
    o.put_vec(f.mass);
    o.put_vec(f.mass_rel);
    o.put_vec(f.sample);
    o.put_vec(f.n_particles);
    o.put_vec(f.velocity);
    o.put_vec(f.phi);
    o.put<std::uint64_t>(f.sample_names.size());
    for (const auto& s : f.sample_names) o.put(s);
    o.put(static_cast<std::int32_t>(f.source));
    o.put(f.m0);
    o.put(f.detection_limit);
    o.put(f.program);
    o.put(f.version);
    o.put(f.configuration);
  }
  return o.bytes;
}

std::vector<ImpactRecord> unpack_records(const std::vector<char>& bytes) {
  In in(bytes);
  std::vector<ImpactRecord> out(in.get<std::uint64_t>());
  for (auto& r : out) {
    r.task.id = in.get<std::int64_t>();
    r.task.name = in.get_string();
    r.task.velocity = in.get<double>();
    r.task.realization = in.get<int>();
    r.task.seed = in.get<std::uint64_t>();
    r.steps = in.get<std::int64_t>();
    r.wall_time = in.get<double>();
    r.stop_reason = in.get<std::int8_t>();
    r.energy_error = in.get<double>();
    r.particles = in.get<std::int64_t>();
    r.broken = in.get<std::int64_t>();
    r.healed = in.get<std::int64_t>();
    r.resumed = in.get<std::uint8_t>() != 0;
    auto& f = r.fragments;
    f.mass = in.get_vec<double>();
    f.mass_rel = in.get_vec<double>();
    f.sample = in.get_vec<std::int64_t>();
    f.n_particles = in.get_vec<std::int64_t>();
    f.velocity = in.get_vec<std::array<double, 3>>();
    f.phi = in.get_vec<double>();
    f.sample_names.resize(in.get<std::uint64_t>());
    for (auto& s : f.sample_names) s = in.get_string();
    f.source = static_cast<Source>(in.get<std::int32_t>());
    f.m0 = in.get<double>();
    f.detection_limit = in.get<double>();
    f.program = in.get_string();
    f.version = in.get_string();
    f.configuration = in.get_string();
  }
  if (!in.done()) throw Error::data("fragsim sweep (MPI)", "record message has trailing bytes");
  return out;
}

}  // namespace detail

bool MpiSession::launched_by_mpirun() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS"}) {
    const char* v = std::getenv(var);
    if (v && std::atoi(v) > 1) return true;
  }
  return false;
}

#ifdef FRAGKIT_HAVE_MPI

bool MpiSession::enabled() { return true; }

MpiSession::MpiSession(int* argc, char*** argv) {
  int flag = 0;
  MPI_Initialized(&flag);
  if (!flag) {
    int provided = 0;
    // Only the main thread calls MPI (after the worker threads joined).
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    initialized_here_ = true;
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (initialized_here_) {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
  }
}

SweepResult run_sweep_mpi(const MpiSession& mpi, const Scene& scene, const std::string& scene_text,
                          const SweepParams& params, const ImpactFunction& impact,
                          const PackingFunction& packing, const ProgressFunction& progress) {
  params.validate(scene);
  const int rank = mpi.rank(), size = mpi.size();
  const double t0 = MPI_Wtime();
  const auto order = detail::execution_order(params);
  // Contiguous blocks of the realization-major order: a packing seed is needed on at most
  // two ranks (built once per rank), and each block still mixes all velocities.
  std::vector<std::size_t> share;
  const std::size_t total = order.size(), ranks = static_cast<std::size_t>(size),
                    me = static_cast<std::size_t>(rank);
  for (std::size_t k = me * total / ranks; k < (me + 1) * total / ranks; ++k)
    share.push_back(order[k]);

  SweepResult local;
  std::string message;
  int failed = 0;
  try {
    local = detail::run_sweep_subset(scene, scene_text, params, share, impact, packing,
                                     rank == 0 ? progress : ProgressFunction{});
  } catch (const std::exception& e) {
    failed = 1;
    message = e.what();
  }
  // Every rank learns whether any failed, so no rank waits for a gather that never comes.
  std::vector<int> flags(static_cast<std::size_t>(size));
  MPI_Allgather(&failed, 1, MPI_INT, flags.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::string failed_ranks;
  for (int r = 0; r < size; ++r)
    if (flags[static_cast<std::size_t>(r)])
      failed_ranks += (failed_ranks.empty() ? "" : ", ") + std::to_string(r);
  if (!failed_ranks.empty()) {
    // rank 0 also collects the messages of the failed ranks
    std::vector<std::string> messages(static_cast<std::size_t>(size));
    if (rank == 0) {
      messages[0] = message;
      for (int r = 1; r < size; ++r) {
        if (!flags[static_cast<std::size_t>(r)]) continue;
        int n = 0;
        MPI_Recv(&n, 1, MPI_INT, r, 11, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        std::string m(static_cast<std::size_t>(n), '\0');
        MPI_Recv(m.data(), n, MPI_CHAR, r, 12, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        messages[static_cast<std::size_t>(r)] = m;
      }
    } else if (failed) {
      int n = static_cast<int>(message.size());
      MPI_Send(&n, 1, MPI_INT, 0, 11, MPI_COMM_WORLD);
      MPI_Send(message.data(), n, MPI_CHAR, 0, 12, MPI_COMM_WORLD);
    }
    std::string first;
    for (int r = 0; r < size && first.empty(); ++r)
      if (flags[static_cast<std::size_t>(r)]) first = messages[static_cast<std::size_t>(r)];
    if (failed && rank != 0) throw Error::numerical("fragsim sweep (MPI)", message);
    throw Error::numerical(
        "fragsim sweep (MPI)",
        fmt::format("rank(s) {} failed; finished impacts are kept in the parts folder. {}",
                    failed_ranks, rank == 0 ? first : "see rank 0"));
  }

  // Gather the records on rank 0.
  std::uint64_t ran = local.ran, resumed = local.resumed, ran_all = 0, resumed_all = 0;
  MPI_Reduce(&ran, &ran_all, 1, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
  MPI_Reduce(&resumed, &resumed_all, 1, MPI_UINT64_T, MPI_SUM, 0, MPI_COMM_WORLD);
  if (rank != 0) {
    auto bytes = detail::pack_records(local.impacts);
    std::uint64_t n = bytes.size();
    MPI_Send(&n, 1, MPI_UINT64_T, 0, 21, MPI_COMM_WORLD);
    // in chunks below INT_MAX bytes
    constexpr std::uint64_t kChunk = 1u << 30;
    for (std::uint64_t off = 0; off < n; off += kChunk)
      MPI_Send(bytes.data() + off, static_cast<int>(std::min(kChunk, n - off)), MPI_CHAR, 0, 22,
               MPI_COMM_WORLD);
    local.complete = false;
    return local;
  }
  SweepResult all;
  all.impacts.resize(order.size());
  std::vector<char> have(order.size(), 0);
  auto place = [&](std::vector<ImpactRecord>&& recs) {
    for (auto& r : recs) {
      const auto id = static_cast<std::size_t>(r.task.id);
      have.at(id) = 1;
      all.impacts[id] = std::move(r);
    }
  };
  place(std::move(local.impacts));
  for (int r = 1; r < size; ++r) {
    std::uint64_t n = 0;
    MPI_Recv(&n, 1, MPI_UINT64_T, r, 21, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::vector<char> bytes(n);
    constexpr std::uint64_t kChunk = 1u << 30;
    for (std::uint64_t off = 0; off < n; off += kChunk)
      MPI_Recv(bytes.data() + off, static_cast<int>(std::min(kChunk, n - off)), MPI_CHAR, r, 22,
               MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    place(detail::unpack_records(bytes));
  }
  for (std::size_t id = 0; id < have.size(); ++id)
    if (!have[id])
      throw Error::data("fragsim sweep (MPI)", fmt::format("impact {} was not gathered", id));
  all.ran = ran_all;
  all.resumed = resumed_all;
  all.complete = true;
  all.wall_time = MPI_Wtime() - t0;
  return all;
}

#else  // no MPI

bool MpiSession::enabled() { return false; }
MpiSession::MpiSession(int*, char***) {}
MpiSession::~MpiSession() = default;

SweepResult run_sweep_mpi(const MpiSession&, const Scene& scene, const std::string& scene_text,
                          const SweepParams& params, const ImpactFunction& impact,
                          const PackingFunction& packing, const ProgressFunction& progress) {
  if (MpiSession::launched_by_mpirun())
    throw Error::parameter(
        "fragsim sweep", "mpi", "requested",
        "fragkit built with MPI (find_package(MPI) failed at configure time; install Open MPI "
        "and rebuild)");
  return run_sweep(scene, scene_text, params, impact, packing, progress);
}

#endif

}  // namespace fragkit::sim
