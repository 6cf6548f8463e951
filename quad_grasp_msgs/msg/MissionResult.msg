# One flown grasp of a mission (quad_bringup mission node), measured on ground truth.
Header header
uint32 grasp                   # 1-based index in the scenario
uint32 grasps                  # how many the scenario has
bool place                     # a place (open at the meeting point) rather than a pick
bool success                   # planned and flown, and held (pick) or released (place)
bool holding                   # gripper holding after the closure
float64 max_closure_error      # max |r_G - r_T| during the planned closure [m] (pick: the target's ground truth)
float64 rms_tracking_error     # RMS |r_B - r_planned| over the maneuver [m]
float64 final_hover_error      # |r_B - r_final| after settling [m]
float64 saturated_time         # time the commanded rotor forces sat at a limit during the maneuver [s]
float64 total_time             # maneuver duration as flown, from its start to the last plan's end [s]
float64 planning_time          # of the first plan [s]
uint32 replans                 # re-plans spliced in flight (free meeting, replan on)
uint32 replans_dropped         # answers dropped: after their splice instant, or not starting on the flown plan
uint32 replans_failed          # re-plan requests the planner refused (the last good plan was flown)
float64 replan_rate            # re-plans answered per second while re-planning [Hz]
float64 replan_time_median     # planner time per re-plan [s]
float64 replan_time_max        # [s]
float64 meeting_shift          # distance from the first plan's meeting point to the flown one [m]
string message
