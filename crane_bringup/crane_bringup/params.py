"""Parameter tables of the crane_bringup nodes (ROS-free, so documentation and tests read them without rclpy)."""
from __future__ import annotations

from crane_description.params import Param, ParamTable

RECORD_PARAMS = ParamTable("recorder", "record topics into a rosbag2 directory (metadata.yaml + MCAP, CDR)", [
    Param("output", "", "bag directory to create ('' = bags/rosbag2_<date>-<time>); must not exist or be empty"),
    Param("topics", "", "comma-separated topic names to record ('' = every topic the regex selects)"),
    Param("regex", "", "record topics whose full name matches this regular expression ('' = none unless "
                       "topics is empty too: then every topic)"),
    Param("exclude", r"^/(rosout|parameter_events)$", "never record topics matching this regular expression"),
    Param("include_hidden", False, "also record hidden topics (a name part starting with '_', e.g. actions)"),
    Param("compression", "none", "MCAP chunk compression", choices=("none", "zstd", "lz4")),
    Param("chunk_size", 1 << 20, "MCAP chunk size before it is written out", unit="B", min=1024),
    Param("flush_interval_s", 0.5, "write the chunk in progress and metadata.yaml at least this often (what a "
                                   "SIGKILL can lose)", unit="s", min=0.0, min_inclusive=False),
    Param("durability", "auto", "subscription durability: auto (transient_local when every publisher offers "
                                "it, so latched state is recorded), volatile, transient_local",
          choices=("auto", "volatile", "transient_local")),
    Param("depth", 20000, "subscription queue depth per topic: what DDS holds for the recorder while it is busy "
                          "(20 s of a 1 kHz IMU); a queue that fills drops its oldest messages (1000 lost IMU "
                          "samples of a lockstep stack running ~7x real time beside other work)", min=1),
    Param("discovery_period_s", 0.2, "how often new topics are looked for", unit="s", min=0.0,
          min_inclusive=False),
    Param("run_info", "", "JSON object stored in the bag (MCAP metadata 'crane_run' and custom_data): scenario, "
                          "run, method, goal...; may be set while recording (ros2 param set)", read_only=False),
])

PLAY_PARAMS = ParamTable("player", "republish a recorded bag with its timing (or a rate factor)", [
    Param("bag", "", "bag directory (or .mcap file) to play"),
    Param("rate", 1.0, "playback speed factor (2 = twice as fast)", min=0.0, min_inclusive=False),
    Param("topics", "", "comma-separated topics to play ('' = all)"),
    Param("remap", "", "comma-separated FROM:=TO topic renames, e.g. /crane/sway:=/replay/sway"),
    Param("order", "log", "log: as recorded (receive time; under load one topic may lead another); stamp: by "
                          "header stamp, the order the plant produced them in, timed by the stamps (a lockstep "
                          "bag plays in sim time)", choices=("log", "stamp")),
    Param("loop", False, "start over at the end"),
    Param("clock", False, "publish /clock from the play time (log time, or the stamps with order stamp)"),
    Param("clock_rate", 100.0, "/clock publications per played second", unit="Hz", min=0.0, min_inclusive=False),
    Param("start_delay_s", 0.5, "wait this long after start-up (discovery) before the first message", unit="s",
          min=0.0),
    Param("wait_for_subscribers", 0, "wait until every played topic has at least this many subscribers",
          min=0),
    Param("wait_timeout_s", 10.0, "give up waiting for subscribers after this long", unit="s", min=0.0),
    Param("qos_reliable", True, "publish reliable (else best effort)"),
    Param("exit_when_done", True, "exit (code 0) when the bag has been played (ignored with loop)"),
])
