"""Small pieces shared by the NAO stack packages. Only the rclpy adapters
(``action_client``, ``lean_spin_node``, ``ros_params``) import rclpy."""
