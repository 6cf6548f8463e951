uint8 OPEN=0
uint8 CLOSE=1
Header header
uint8 command   # OPEN or CLOSE
