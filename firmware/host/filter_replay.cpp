// filter_replay: the host's run of the firmware's on-board filter over raw samples, for
// comparing board/imu with the same filter on the same frames. Reads lines
//   n ax ay az gx gy gz has_mag mx my mz        (counts, as board/raw carries them)
// from stdin and writes "n w x y z" (sensor to ENU) after each sample: Mahony<double>
// (or Decoupled with --decoupled) with the firmware's default gains, datasheet scales
// and the nominal sample period (--rate-hz, default 400).
#include <cstdio>
#include <cstring>
#include <string>

#include "firmware/board_config.h"
#include "imu_fusion/orientation/decoupled.h"
#include "imu_fusion/orientation/mahony.h"

template <class Filter>
int run(Filter& f, double dt) {
  long n;
  double a[3], g[3], m[3];
  int has_mag;
  while (std::scanf("%ld %lf %lf %lf %lf %lf %lf %d %lf %lf %lf", &n, &a[0], &a[1], &a[2], &g[0], &g[1], &g[2],
                    &has_mag, &m[0], &m[1], &m[2]) == 11) {
    double acc[3], gyr[3], mag[3];
    for (int i = 0; i < 3; ++i) {
      acc[i] = a[i] * static_cast<double>(firmware::kAccelMps2PerCount);
      gyr[i] = g[i] * static_cast<double>(firmware::kGyroRadpsPerCount);
      mag[i] = m[i] * static_cast<double>(firmware::kMagTeslaPerCount);
    }
    f.update(gyr, acc, dt);
    if (has_mag) f.updateMag(mag);
    const auto q = f.quaternion();
    std::printf("%ld %.9f %.9f %.9f %.9f\n", n, q.w, q.x, q.y, q.z);
  }
  return 0;
}

int main(int argc, char** argv) {
  double rate = 400.0;
  bool decoupled = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--decoupled") == 0) decoupled = true;
    else if (std::strcmp(argv[i], "--rate-hz") == 0 && i + 1 < argc) rate = std::stod(argv[++i]);
  }
  firmware::BoardConfig c;
  if (decoupled) {
    imu_fusion::orientation::Decoupled<double> f;
    return run(f, 1.0 / rate);
  }
  imu_fusion::orientation::MahonyParams<double> p;
  p.kp = c.mahony_kp;
  p.ki = c.mahony_ki;
  imu_fusion::orientation::Mahony<double> f(p);
  return run(f, 1.0 / rate);
}
