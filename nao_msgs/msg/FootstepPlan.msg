# A sequence of footsteps from a footstep planner, in header.frame_id (odom or map).

std_msgs/Header header

# Sole poses the plan starts from (left and right foot before the first step).
Footstep start_left
Footstep start_right

# Steps in execution order; feet alternate.
Footstep[] steps

# Path cost of the plan (sum of transition costs, same units as the planner's cost model).
float64 cost

# Suboptimality bound of the returned plan: the inflation of the search pass that returned it
# (ARA*: min(epsilon, cost / min over OPEN and INCONS of g + h)). A proof, cost <= epsilon *
# optimal cost (1.0 = optimal), with the admissible heuristics (euclidean, euclidean_step,
# geodesic); with the planner's default heuristic, dijkstra, which is not admissible, it is
# the same number but not a guarantee (measured: plans at epsilon 1.0 up to 0.3 % above the
# optimum on the benchmark maps).
float64 epsilon

# Wall-clock time spent planning [s].
float64 planning_time

# Number of states expanded by the search.
int64 expanded_states

# Name of the algorithm that produced the plan (e.g. "astar", "weighted_astar", "arastar").
string planner
