#pragma once
// Digital Butterworth low-pass of order n by the bilinear transform with prewarping, as a
// cascade of second-order sections (plus one first-order section for odd n), each in direct
// form II transposed. Design off the scan path; filtering allocation-free on caller memory.
//
// Analog prototype poles s_k = wc exp(j (pi/2 + (2k+1) pi/(2n))), k = 0..n-1 (Butterworth 1930;
// Oppenheim & Schafer, Discrete-Time Signal Processing, 3rd ed., §7.3). A conjugate pair gives
// H(s) = wc^2/(s^2 + 2 sin(theta_k) wc s + wc^2), theta_k = (2k+1) pi/(2n); the bilinear
// transform s = (2/h)(1 - z^-1)/(1 + z^-1) with wc prewarped to (2/h) tan(omega_c h/2) puts the
// -3 dB point exactly at omega_c. With K = tan(omega_c h/2), q = 2 sin(theta_k):
//   b = K^2 [1, 2, 1]/(1 + qK + K^2), a = [1, 2(K^2 - 1), 1 - qK + K^2]/(1 + qK + K^2)
// and for the real pole of odd n: b = K [1, 1]/(1 + K), a = [1, (K - 1)/(1 + K)].
// The digital magnitude is |H(e^{j w h})| = 1/sqrt(1 + (tan(w h/2)/K)^(2n)), the analytic
// |H| = 1/sqrt(1 + (w/wc)^(2n)) at the prewarped frequency (tested against scipy.signal.butter).
#include <span>
#include <vector>

namespace plcrt::butter {

struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;  // a0 = 1
};

// Sections for order n >= 1, cut-off fc_hz (0 < fc < fs/2) and sample period h_s.
std::vector<Biquad> design_lowpass(int order, double fc_hz, double h_s);

// Overall transfer function coefficients (b, a), highest power of z^-1 last, from the sections.
void to_transfer_function(const std::vector<Biquad>& sos, std::vector<double>& b, std::vector<double>& a);

// One sample through the cascade; `state` holds 2 doubles per section (DF2T memory).
double filter_step(std::span<const Biquad> sos, std::span<double> state, double u);
// Sets `state` to the steady state of a constant input u (DC gain 1: y = u).
void set_steady_state(std::span<const Biquad> sos, std::span<double> state, double u);

}  // namespace plcrt::butter
