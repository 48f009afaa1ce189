// The motion model's checksum: SHA-256 over its parameters in a fixed binary layout, the
// identity an abstraction file records of the model its kernels were computed from.

#include <cstdint>
#include <string>

#include "abstraction/detail/sha256.hpp"
#include "abstraction/kernel.hpp"

namespace hrisk::abstraction {

namespace {

void append_bytes(std::string& s, const void* p, std::size_t n) {
  s.append(static_cast<const char*>(p), n);
}
void append_double(std::string& s, double x) { append_bytes(s, &x, sizeof x); }
void append_pdf(std::string& s, const models::KernelSumPdf& f) {
  append_double(s, f.lower());
  append_double(s, f.upper());
  const std::uint64_t n = f.kernels().size();
  append_bytes(s, &n, sizeof n);
  for (const models::Kernel& k : f.kernels()) {
    append_double(s, k.weight);
    append_double(s, k.centre);
    append_double(s, k.width);
  }
}

}  // namespace

std::string motion_model_checksum(const models::HumanMotionParameters& p) {
  // dt is left out: an abstraction may apply the pdfs at another step (see hrisk abstract).
  std::string s = "hrisk-motion-parameters-1";
  append_double(s, p.standing_speed);
  for (const auto* e : {&p.speed_edges, &p.a_par_edges, &p.a_perp_edges}) {
    const std::uint64_t n = e->size();
    append_bytes(s, &n, sizeof n);
    for (double x : *e) append_double(s, x);
  }
  for (std::size_t i : p.cell_pdf) {
    const std::uint64_t v = i;
    append_bytes(s, &v, sizeof v);
  }
  const std::uint64_t st = p.standing_pdf;
  append_bytes(s, &st, sizeof st);
  for (const models::MotionPdfs& m : p.pdfs) {
    append_pdf(s, m.a_par);
    append_pdf(s, m.a_perp);
  }
  return detail::sha256_hex(s);
}

}  // namespace hrisk::abstraction
