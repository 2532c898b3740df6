# DNV-ST-0111 (2021) Table 2-1: the environment of each DP capability number (Beaufort).
# wind_m_s: mean wind at 10 m (used as the vessel model's 1-h mean; the standard's
# averaging period was not confirmed), hs_m: significant wave height, tp_s: peak period,
# current_m_s: current speed. Wind, waves and current are collinear.
name: DNV-ST-0111 Table 2-1
steps:
  - {number: 1, wind_m_s: 1.5, hs_m: 0.1, tp_s: 3.5, current_m_s: 0.25}
  - {number: 2, wind_m_s: 3.4, hs_m: 0.4, tp_s: 4.5, current_m_s: 0.50}
  - {number: 3, wind_m_s: 5.4, hs_m: 0.8, tp_s: 5.5, current_m_s: 0.75}
  - {number: 4, wind_m_s: 7.9, hs_m: 1.3, tp_s: 6.5, current_m_s: 0.75}
  - {number: 5, wind_m_s: 10.7, hs_m: 2.1, tp_s: 7.5, current_m_s: 0.75}
  - {number: 6, wind_m_s: 13.8, hs_m: 3.1, tp_s: 8.5, current_m_s: 0.75}
  - {number: 7, wind_m_s: 17.1, hs_m: 4.2, tp_s: 9.0, current_m_s: 0.75}
  - {number: 8, wind_m_s: 20.7, hs_m: 5.7, tp_s: 10.0, current_m_s: 0.75}
  - {number: 9, wind_m_s: 24.4, hs_m: 7.4, tp_s: 10.5, current_m_s: 0.75}
  - {number: 10, wind_m_s: 28.4, hs_m: 9.5, tp_s: 11.5, current_m_s: 0.75}
  - {number: 11, wind_m_s: 32.6, hs_m: 12.1, tp_s: 12.0, current_m_s: 0.75}
