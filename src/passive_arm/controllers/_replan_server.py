"""The re-planning worker process's entry point (:class:`~.replan_worker.ProcessService`)."""

from passive_arm.controllers.replan_worker import serve_standard_streams

if __name__ == "__main__":
    serve_standard_streams()
