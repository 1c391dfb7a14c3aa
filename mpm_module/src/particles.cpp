#include "mpm/particles.h"

#include <algorithm>

namespace mpm {

void ParticleStore::reserve(std::size_t n) {
  x_.reserve(3 * n);
  v_.reserve(3 * n);
  mass_.reserve(n);
  volume0_.reserve(n);
  F_.reserve(9 * n);
  C_.reserve(9 * n);
  tau_.reserve(9 * n);
  q_.reserve(n);
  vc_.reserve(n);
  w_.reserve(n);
  id_.reserve(n);
}

std::size_t ParticleStore::add(const double x[3], const double v[3], double mass, double volume0, double weight,
                               long id) {
  x_.insert(x_.end(), x, x + 3);
  v_.insert(v_.end(), v, v + 3);
  mass_.push_back(mass);
  volume0_.push_back(volume0);
  const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  F_.insert(F_.end(), I, I + 9);
  C_.insert(C_.end(), 9, 0.0);
  tau_.insert(tau_.end(), 9, 0.0);
  q_.push_back(0.0);
  vc_.push_back(0.0);
  w_.push_back(weight);
  id_.push_back(static_cast<double>(id));
  return size() - 1;
}

namespace {
template <int W>
void move_record(std::vector<double> &a, std::size_t from, std::size_t to) {
  std::copy(a.begin() + W * from, a.begin() + W * from + W, a.begin() + W * to);
  a.resize(a.size() - W);
}
}  // namespace

void ParticleStore::remove(std::size_t i) {
  const std::size_t last = size() - 1;
  move_record<3>(x_, last, i);
  move_record<3>(v_, last, i);
  move_record<1>(mass_, last, i);
  move_record<1>(volume0_, last, i);
  move_record<9>(F_, last, i);
  move_record<9>(C_, last, i);
  move_record<9>(tau_, last, i);
  move_record<1>(q_, last, i);
  move_record<1>(vc_, last, i);
  move_record<1>(w_, last, i);
  move_record<1>(id_, last, i);
}

void ParticleStore::pack(std::size_t i, double *b) const {
  b = std::copy_n(&x_[3 * i], 3, b);
  b = std::copy_n(&v_[3 * i], 3, b);
  *b++ = mass_[i];
  *b++ = volume0_[i];
  b = std::copy_n(&F_[9 * i], 9, b);
  b = std::copy_n(&C_[9 * i], 9, b);
  b = std::copy_n(&tau_[9 * i], 9, b);
  *b++ = q_[i];
  *b++ = vc_[i];
  *b++ = w_[i];
  *b++ = id_[i];
}

void ParticleStore::unpack_append(const double *b) {
  x_.insert(x_.end(), b, b + 3);
  b += 3;
  v_.insert(v_.end(), b, b + 3);
  b += 3;
  mass_.push_back(*b++);
  volume0_.push_back(*b++);
  F_.insert(F_.end(), b, b + 9);
  b += 9;
  C_.insert(C_.end(), b, b + 9);
  b += 9;
  tau_.insert(tau_.end(), b, b + 9);
  b += 9;
  q_.push_back(*b++);
  vc_.push_back(*b++);
  w_.push_back(*b++);
  id_.push_back(*b++);
}

ParticleViews ParticleStore::views() {
  ParticleViews p;
  p.count = size();
  p.x = Vec3View(x_.data());
  p.v = Vec3View(v_.data());
  p.mass = ScalarView(mass_.data());
  p.volume0 = ScalarView(volume0_.data());
  p.F = Mat3View(F_.data());
  p.C = Mat3View(C_.data());
  p.tau = Mat3View(tau_.data());
  p.hardening = ScalarView(q_.data());
  p.volume_correction = ScalarView(vc_.data());
  p.weight = ScalarView(w_.data());
  return p;
}

}  // namespace mpm
