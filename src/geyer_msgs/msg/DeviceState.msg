# The device (exoskeleton) between the assistance controller and the joints, at one walker
# tick. Per actuated joint (joint_names), clinical convention as everywhere: hip flexion,
# knee flexion and ankle dorsiflexion positive; N·m, rad, rad/s, W.

std_msgs/Header header               # stamp: sim time
string[] joint_names                 # the actuated joints (JOINT_NAMES order)
float64[] commanded_torque           # the controller's command as the walker received it
float64[] received_torque            # the command reaching the actuator (after bus latency and loss)
float64[] actuator_torque            # actuator torque (second-order tracking, within its limits)
float64[] delivered_torque           # torque of the interface (cuffs, straps) on the joint
float64[] actuator_angle             # actuator output angle (equals the joint angle without deflection)
float64[] actuator_velocity          # its rate
float64[] interface_deflection       # actuator angle minus joint angle
float64[] mechanical_power           # delivered torque × joint velocity: power into the limb
