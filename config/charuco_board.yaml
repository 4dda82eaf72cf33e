# The cell's ChArUco calibration board (brickkit calibrate): 9 x 7 squares of 45 mm with
# 4x4 ArUco markers of 30 mm, printed without margin (DrawBoard: OpenCV's layout, 405 x 315 mm).
# The markers leave 7.5 mm of white to the chessboard corners, so that refining a corner in
# the overhead camera's 640 x 480 images is not drawn to a marker's corner.
squares_x: 9
squares_y: 7
square_length: 0.045
marker_length: 0.030
dictionary: DICT_4X4_50
