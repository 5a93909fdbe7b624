// Builds the default Peacock trajectory bank (section III.D, eq. 4) and prints what it is:
// grid, sizes, sample spacing and the peak yaw rate of its first steps. Checks one true fact:
// every first-step end lies at l_traj from the vehicle, in its grid direction.
#include <cmath>
#include <iostream>

#include <real/real.hpp>

int main() {
  const real::PeacockOptions options;
  const real::PeacockBank bank(options);
  const real::PlacedPeacockBank placed = bank.place(real::Vec3(0, 0, 1), 0.0);
  double worst_end_error = 0.0, peak_yaw_rate = 0.0;
  for (int i = 0; i < bank.pitchCount(); ++i) {
    for (int j = 0; j < bank.yawCount(); ++j) {
      const real::Vec3 expected =
          real::Vec3(0, 0, 1) + options.trajectory_length * real::PeacockBank::direction(bank.pitch(i), bank.yaw(j));
      worst_end_error = std::max(worst_end_error, (placed.endPoint_W(i, j) - expected).norm());
      const real::Trajectory step = placed.firstStepTrajectory(i, j, 0.0);
      for (int k = 0; k <= 200; ++k) {
        peak_yaw_rate = std::max(peak_yaw_rate, std::abs(step.sample(step.duration() * k / 200).yaw_rate));
      }
    }
  }
  const int first = bank.pitchCount() * bank.yawCount();
  const int second = first * bank.secondYawCount();
  std::cout << "Peacock bank (defaults, Table I)\n"
            << "  v_max " << options.v_max << " m/s, l_traj " << options.trajectory_length << " m, T "
            << bank.stepDuration() << " s\n"
            << "  first steps: " << bank.pitchCount() << " pitch x " << bank.yawCount() << " yaw = " << first
            << " (pitch +-" << options.pitch_spread << " rad, yaw +-" << options.yaw_spread << " rad)\n"
            << "  second steps: " << second << " (" << bank.secondYawCount() << " per first step, +-"
            << options.second_yaw_spread << " rad)\n"
            << "  samples: " << bank.firstSampleCount() << " per first step, " << bank.secondSampleCount()
            << " per second step, " << first * bank.firstSampleCount() + second * bank.secondSampleCount()
            << " in all, largest gap " << bank.maxGap() << " m\n"
            << "  peak first-step yaw rate " << peak_yaw_rate << " rad/s (limit " << options.yaw_rate_max << ")\n"
            << "  worst end-point error " << worst_end_error << " m\n";
  return (worst_end_error < 1e-9 && peak_yaw_rate <= options.yaw_rate_max) ? 0 : 1;
}
