"""safety_pipeline: safe landing of a multirotor in populated areas (YOLO + Temporal OctoMap + landing commander)."""
