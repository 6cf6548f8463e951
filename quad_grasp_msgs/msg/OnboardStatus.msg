# Onboard attitude loop status (published at 10 Hz and on every change of mode or of landed).
uint8 MODE_WAITING=0    # no command received yet: hover thrust, rates damped
uint8 MODE_TRACKING=1   # following base-station commands
uint8 MODE_FAILSAFE=2   # commands stopped: levelling and descending gently
Header header
uint8 mode
float64 command_age     # time since the last command [s]
uint32 commands         # commands received
uint32 commands_lost    # gaps in the command sequence numbers
bool saturated          # the last allocation hit a rotor limit
bool landed             # failsafe: on the ground (a descent asked and not made), rotors at their minimum
