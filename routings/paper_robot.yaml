# The prototype of the paper: 10 disks 2 mm thick, 20 mm apart,
# 12 holes of 1.3 mm on a circle of radius 8 mm. Shared by the paper's routings.
robot:
  L0: 180            # mm, disk 0 to disk 9
  n: 9               # segments (10 disks)
  a: 8               # mm, radius of the hole circle
  holes: 12          # every 30 degrees; the cable starts in hole 0 (x axis)
  disk_radius: 10    # mm, assumed (the paper does not give it): drawing and disk-contact check
  disk_thickness: 2  # mm
