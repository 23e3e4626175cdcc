#include "imu_board_driver/sim/truth_csv.h"

#include <cerrno>
#include <cstring>

namespace imu_board {
namespace sim {

const char* TruthCsvWriter::header() {
  return "t_board_s,t_flight_s,ts_us,n,lap,"
         "pos_e_m,pos_n_m,pos_u_m,lat_deg,lon_deg,alt_ellipsoid_m,alt_msl_m,"
         "vel_e_mps,vel_n_mps,vel_u_mps,acc_e_mps2,acc_n_mps2,acc_u_mps2,"
         "qw,qx,qy,qz,wx_radps,wy_radps,wz_radps,"
         "accel_x_mps2,accel_y_mps2,accel_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,"
         "mag_x_t,mag_y_t,mag_z_t,pressure_pa,temperature_degc,hdop,gps_outage,on_ground\n";
}

TruthCsvWriter::~TruthCsvWriter() { close(); }

bool TruthCsvWriter::open(const std::string& path, unsigned every_n, std::string& error) {
  close();
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) {
    error = "cannot write " + path + ": " + std::strerror(errno);
    return false;
  }
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  every_n_ = every_n == 0 ? 1 : every_n;
  count_ = lines_ = 0;
  std::fputs(header(), file_);
  return true;
}

void TruthCsvWriter::write(const TruthSample& s) {
  if (!file_) return;
  if (count_++ % every_n_ != 0) return;
  const VehicleState& v = s.state;
  const SensorTruth& t = s.sensors;
  std::fprintf(file_,
               "%.6f,%.6f,%u,%d,%d,"
               "%.4f,%.4f,%.4f,%.9f,%.9f,%.4f,%.4f,"
               "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,"
               "%.9f,%.9f,%.9f,%.9f,%.7f,%.7f,%.7f,"
               "%.6f,%.6f,%.6f,%.7f,%.7f,%.7f,"
               "%.4e,%.4e,%.4e,%.3f,%.3f,%.2f,%d,%d\n",
               s.t_board_s, s.t_flight_s, s.ts_us, s.n, s.lap,
               v.position_enu_m.x(), v.position_enu_m.y(), v.position_enu_m.z(), s.lat_deg, s.lon_deg,
               s.alt_ellipsoid_m, s.alt_msl_m,
               v.velocity_enu_mps.x(), v.velocity_enu_mps.y(), v.velocity_enu_mps.z(),
               v.accel_enu_mps2.x(), v.accel_enu_mps2.y(), v.accel_enu_mps2.z(),
               v.q_body_to_enu.w(), v.q_body_to_enu.x(), v.q_body_to_enu.y(), v.q_body_to_enu.z(),
               v.omega_body_radps.x(), v.omega_body_radps.y(), v.omega_body_radps.z(),
               t.accel_mps2.x(), t.accel_mps2.y(), t.accel_mps2.z(),
               t.gyro_radps.x(), t.gyro_radps.y(), t.gyro_radps.z(),
               t.mag_tesla.x(), t.mag_tesla.y(), t.mag_tesla.z(), t.pressure_pa, t.temperature_degc,
               s.hdop, s.gps_outage ? 1 : 0, v.on_ground ? 1 : 0);
  ++lines_;
}

void TruthCsvWriter::close() {
  if (file_) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

}  // namespace sim
}  // namespace imu_board
