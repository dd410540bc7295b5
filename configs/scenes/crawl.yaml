name: crawl
description: "crawl on knees and forearms (or hands) under a low table"
robot: talos
generator: crawl
