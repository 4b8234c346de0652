#include <engine/anim/euler.hpp>

#include <algorithm>
#include <cmath>

namespace engine::anim {
namespace {
int axis_index(char a) { return a == 'X' ? 0 : a == 'Y' ? 1 : 2; }
glm::vec3 axis_vec(int i) {
  glm::vec3 v(0.0f);
  v[i] = 1.0f;
  return v;
}
}  // namespace

glm::quat euler_to_quat(const std::array<char, 3>& axes, const glm::vec3& degrees) {
  glm::quat q(1, 0, 0, 0);
  for (int k = 0; k < 3; ++k) q = q * glm::angleAxis(glm::radians(degrees[k]), axis_vec(axis_index(axes[std::size_t(k)])));
  return glm::normalize(q);
}

// For R = Ri(a) Rj(b) Rk(c) with (i, j, k) a permutation of the axes and s its parity sign:
//   b = asin(s * M[i][k]),  a = atan2(-s * M[j][k], M[k][k]),  c = atan2(-s * M[i][j], M[i][i])
// where M[r][c] is row r, column c (glm stores columns first, so M[r][c] = m[c][r]).
glm::vec3 quat_to_euler(const std::array<char, 3>& axes, const glm::quat& q) {
  glm::mat3 m = glm::mat3_cast(glm::normalize(q));
  auto M = [&](int r, int c) { return double(m[c][r]); };
  int i = axis_index(axes[0]), j = axis_index(axes[1]), k = axis_index(axes[2]);
  double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  double b = std::asin(std::clamp(s * M(i, k), -1.0, 1.0));
  double a, c;
  if (std::abs(s * M(i, k)) < 0.9999999) {
    a = std::atan2(-s * M(j, k), M(k, k));
    c = std::atan2(-s * M(i, j), M(i, i));
  } else {  // gimbal lock: put all of the remaining rotation into a
    a = std::atan2(s * M(k, j), M(j, j));
    c = 0.0;
  }
  return glm::degrees(glm::vec3(float(a), float(b), float(c)));
}

}  // namespace engine::anim
