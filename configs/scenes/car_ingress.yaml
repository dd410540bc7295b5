name: car_ingress
description: "get into a car seat using the door frame and the steering wheel (Fig. 14)"
robot: g1
generator: car_ingress
