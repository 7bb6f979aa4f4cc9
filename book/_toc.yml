# Table of contents. Every lab in ../labs must be listed here (a test checks it).
format: jb-book
root: intro
parts:
  - caption: The course
    chapters:
      - file: course/running
      - file: course/map
      - file: course/instructors
      - file: course/reproduction
        sections:
          - glob: course/reproduction/lab*
      - file: course/calibration
      - file: course/coverage
  - caption: Theory
    chapters:
      - file: theory/definitions
      - file: theory/sampled_data_rig
      - file: theory/absolute_stability
  - caption: Labs
    chapters:
      - file: labs/00_virtual_lab_tour
      - file: labs/01_plant_identification
      - file: labs/02_rigid_body_pd_pid
      - file: labs/03_disturbance_rejection
      - file: labs/04_collocated_pd
      - file: labs/05_noncollocated_notch
      - file: labs/06_pole_placement
      - file: labs/07_lqr
      - file: labs/08_practical_effects
      - file: labs/09_parameter_sensitivity
      - file: labs/10_output_disturbance
      - file: labs/11_nyquist_stable_control
      - file: labs/12_actuator_domains
      - file: labs/13_gain_decreasing_ndc
      - file: labs/14_plr_and_plrqc
  - caption: Further experiments (§6.11i)
    chapters:
      - file: labs/15_digital_design
      - file: labs/16_observer_lqg
      - file: labs/17_feedforward_tracking
      - file: labs/18_modes_and_robustness
  - caption: Reference
    chapters:
      - file: api/index
        sections:
          - file: api/rig
          - file: api/linear
          - file: api/nonlinear
          - file: api/obrien2019
          - file: api/course
