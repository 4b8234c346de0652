// The hand-set simulator exactly as it was before sensor models existed (a frozen copy of
// engine/anim/src/kinect_sim.cpp at d531324, renamed), the oracle for "no model, same output".
#define kinect_simulate kinect_simulate_reference
#include "kinect_sim_reference.inc"
