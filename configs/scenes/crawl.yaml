name: crawl
description: "crawl on knees and forearms (or hands) under a low table"
robot: g1
generator: crawl
