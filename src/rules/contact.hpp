#pragma once
// What a collision rule may look at when it chooses the restitution coefficient of one contact.
namespace granshear {

struct Contact {
  double normal_speed;  // |q_hat . v_ij| > 0, the approach speed along the line of centres
  double since_i;       // time since sphere i last collided (infinity if never)
  double since_j;       // time since sphere j last collided
};

}  // namespace granshear
