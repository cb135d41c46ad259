"""rosbag2 directories with one MCAP file, without ROS: writing (the recorder) and reading (compare, play).

Layout as rosbag2's MCAP storage writes it: ``<bag>/metadata.yaml`` (rosbag2 bagfile information, version 9)
and ``<bag>/<bag>_0.mcap`` (profile ``ros2``, schemas encoded ``ros2msg``, messages ``cdr``). The writer
finalizes a chunk every ``flush_interval_s`` (and whenever a chunk reaches ``chunk_size`` bytes) and then
rewrites ``metadata.yaml`` with the counts so far, so a recorder killed with SIGKILL leaves every message up to
the last flush readable (:func:`iter_messages` falls back to a streaming read of a file without summary).
Run information (scenario, run, method, goal...) is stored as an MCAP metadata record ``crane_run`` and in
``custom_data`` of metadata.yaml.
"""
from __future__ import annotations

import functools
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import yaml

from . import msgdefs

RUN_INFO = "crane_run"  # MCAP metadata record name and custom_data key of the run information


def _qos_v9(profile: dict) -> dict:
    """A QoS dict in rosbag2 v9 metadata form from {reliability, durability, depth, history}."""
    zero = {"sec": 0, "nsec": 0}
    inf = {"sec": 2147483647, "nsec": 4294967295}
    return {"history": profile.get("history", "keep_last"), "depth": int(profile.get("depth", 10)),
            "reliability": profile.get("reliability", "reliable"),
            "durability": profile.get("durability", "volatile"),
            "deadline": inf if profile.get("deadline_infinite", True) else zero,
            "lifespan": inf if profile.get("lifespan_infinite", True) else zero,
            "liveliness": profile.get("liveliness", "automatic"),
            "liveliness_lease_duration": inf, "avoid_ros_namespace_conventions": False}


class _NoAliasDumper(getattr(yaml, "CSafeDumper", yaml.SafeDumper)):
    """Plain YAML without anchors/aliases (rosbag2's reader expects every mapping written out). libyaml's
    emitter when PyYAML has it (the same text, ~4× less CPU: metadata.yaml is rewritten at every flush, and
    the pure-Python emitter was a third of the recorder's CPU in a closed-loop run)."""

    def ignore_aliases(self, data) -> bool:
        return True


def _dump(data) -> str:
    return yaml.dump(data, Dumper=_NoAliasDumper, sort_keys=False)


def _qos_yaml(profiles: list[dict]) -> str:
    """rosbag2 stores the offered QoS profiles as a YAML string (in metadata.yaml and the channel metadata)."""
    return _dump([_qos_v9(p) for p in profiles])


@dataclass
class _Topic:
    name: str
    msgtype: str
    channel_id: int
    qos: list[dict]
    count: int = 0


class BagWriter:
    """Write serialized (CDR) messages into a new rosbag2 directory with one MCAP file."""

    def __init__(self, path: str | os.PathLike, *, compression: str = "none", chunk_size: int = 1 << 20,
                 flush_interval_s: float = 1.0, run_info: dict | None = None):
        from mcap.writer import CompressionType, Writer

        if compression not in ("none", "zstd", "lz4"):
            raise ValueError(f"compression: must be none, zstd or lz4, got {compression!r}")
        if chunk_size <= 0:
            raise ValueError(f"chunk_size: must be > 0 bytes, got {chunk_size}")
        self.path = Path(path)
        if self.path.exists() and any(self.path.iterdir()):
            raise FileExistsError(f"output: bag directory {self.path} exists and is not empty")
        self.path.mkdir(parents=True, exist_ok=True)
        self.mcap_path = self.path / f"{self.path.name}_0.mcap"
        self._stream = open(self.mcap_path, "wb")
        kind = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}[compression]
        self._writer = Writer(self._stream, chunk_size=chunk_size, compression=kind)
        self._writer.start(profile="ros2", library="crane_bringup recorder")
        self.compression = compression
        self.flush_interval_s = flush_interval_s
        self.topics: dict[str, _Topic] = {}
        self._schemas: dict[str, int] = {}
        self.start_ns: int | None = None
        self.end_ns: int | None = None
        self.run_info = dict(run_info or {})
        self._last_flush = time.monotonic()
        self._closed = False
        self._write_metadata()

    # ---- topics and messages ----------------------------------------------------------------------------
    def add_topic(self, name: str, msgtype: str, qos: list[dict] | None = None, schema: str = "") -> None:
        """Register a topic (KeyError if its type is unknown to the type store). ``schema``: the ros2msg
        definition the messages were serialized with, when it is not the installed one (a copied old bag)."""
        if name in self.topics:
            return
        msgtype = msgdefs.normalize(msgtype)
        if msgtype not in self._schemas:
            self._schemas[msgtype] = self._writer.register_schema(msgtype, "ros2msg",
                                                                  (schema or msgdefs.msgdef(msgtype)).encode())
        qos = list(qos or [{}])
        cid = self._writer.register_channel(name, "cdr", self._schemas[msgtype],
                                            {"offered_qos_profiles": _qos_yaml(qos), "topic_type_hash": ""})
        self.topics[name] = _Topic(name, msgtype, cid, qos)

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        t = self.topics[topic]
        self._writer.add_message(t.channel_id, log_time=log_time_ns, data=data,
                                 publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
                                 sequence=t.count)
        t.count += 1
        self.start_ns = log_time_ns if self.start_ns is None else min(self.start_ns, log_time_ns)
        self.end_ns = log_time_ns if self.end_ns is None else max(self.end_ns, log_time_ns)
        if time.monotonic() - self._last_flush >= self.flush_interval_s:
            self.flush()

    def flush(self) -> None:
        """Finish the chunk in progress, write it out and rewrite metadata.yaml with the counts so far."""
        self._writer.flush()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._write_metadata()
        self._last_flush = time.monotonic()

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self.topics.values())

    def counts(self) -> dict[str, int]:
        return {name: t.count for name, t in self.topics.items()}

    def set_run_info(self, run_info: dict) -> None:
        """Replace the run information (stored at the next flush in metadata.yaml, at close in the MCAP)."""
        self.run_info = dict(run_info)
        self._write_metadata()

    def close(self) -> None:
        """Write the run information, the summary (index, statistics) and the final metadata.yaml."""
        if self._closed:
            return
        self._closed = True
        if self.run_info:
            self._writer.add_metadata(RUN_INFO, {k: _text(v) for k, v in self.run_info.items()})
        self._writer.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self._stream.close()
        self._write_metadata()

    # ---- metadata.yaml ----------------------------------------------------------------------------------
    def _write_metadata(self) -> None:
        start = self.start_ns or 0
        duration = (self.end_ns - start) if self.end_ns is not None else 0
        count = self.message_count
        info = {
            "version": 9,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": t.name, "type": t.msgtype, "serialization_format": "cdr",
                                    "offered_qos_profiles": [_qos_v9(q) for q in t.qos],
                                    "type_description_hash": ""},
                 "message_count": t.count} for t in self.topics.values()],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.mcap_path.name],
            "files": [{"path": self.mcap_path.name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": count}],
            "custom_data": {RUN_INFO: json.dumps(self.run_info)} if self.run_info else None,
            "ros_distro": "jazzy",
        }
        tmp = self.path / "metadata.yaml.tmp"
        tmp.write_text(_dump({"rosbag2_bagfile_information": info}))
        tmp.replace(self.path / "metadata.yaml")


def _text(value) -> str:
    return value if isinstance(value, str) else json.dumps(value)


# ---- reading ------------------------------------------------------------------------------------------------
@dataclass
class BagMessage:
    topic: str
    msgtype: str
    log_time_ns: int
    data: bytes
    schema: str = ""  #: the ros2msg definition the bag stores for msgtype (decode old bags with it)


@dataclass
class BagInfo:
    path: Path
    mcap_path: Path
    counts: dict[str, int] = field(default_factory=dict)
    types: dict[str, str] = field(default_factory=dict)
    run_info: dict = field(default_factory=dict)
    complete: bool = True  # False: the file has no summary (the recorder was killed); read by streaming


def mcap_file(path: str | os.PathLike) -> Path:
    """The .mcap of a bag directory (or the file itself)."""
    p = Path(path)
    if p.is_file():
        return p
    if not p.is_dir():
        raise FileNotFoundError(f"no bag at {p}")
    files = sorted(p.glob("*.mcap"))
    if not files:
        raise FileNotFoundError(f"no .mcap file in {p}")
    return files[0]


def _records(path: Path, topics: set[str] | None) -> Iterator[tuple[object, object, object]]:
    """(schema, channel, message) of an MCAP file, indexed when it has a summary, else streamed to the last
    complete record (a killed recorder)."""
    from mcap.exceptions import McapError
    from mcap.reader import NonSeekingReader, SeekingReader

    with open(path, "rb") as f:
        try:
            reader = SeekingReader(f)
            summary = reader.get_summary()
        except (McapError, EOFError, ValueError, OSError):
            summary = None
        if summary is not None:
            yield from reader.iter_messages(topics=list(topics) if topics else None, log_time_order=False)
            return
    with open(path, "rb") as f:
        reader = NonSeekingReader(f)
        it = reader.iter_messages(topics=list(topics) if topics else None, log_time_order=False)
        while True:
            try:
                item = next(it)
            except StopIteration:
                return
            except (McapError, EOFError, ValueError, OSError, AssertionError, KeyError):
                return  # truncated tail after the last complete chunk
            yield item


def _schema_text(schema) -> str:
    if schema is None or getattr(schema, "encoding", "") != "ros2msg":
        return ""
    return _decoded(bytes(schema.data))


@functools.lru_cache(maxsize=64)
def _decoded(data: bytes) -> str:
    return data.decode("utf-8", errors="replace")


def iter_messages(path: str | os.PathLike, topics: list[str] | set[str] | None = None) -> Iterator[BagMessage]:
    """Every message of a bag in file order (CDR bytes)."""
    sel = set(topics) if topics else None
    for schema, channel, message in _records(mcap_file(path), sel):
        yield BagMessage(channel.topic, schema.name if schema else "", message.log_time, bytes(message.data),
                         _schema_text(schema))


def bag_info(path: str | os.PathLike) -> BagInfo:
    """Topic counts and types (counted from the file itself), run information, whether the file is complete."""
    from mcap.exceptions import McapError
    from mcap.reader import SeekingReader

    mcap = mcap_file(path)
    info = BagInfo(Path(path), mcap)
    with open(mcap, "rb") as f:
        try:
            reader = SeekingReader(f)
            summary = reader.get_summary()
            for meta in reader.iter_metadata():
                if meta.name == RUN_INFO:
                    info.run_info = {k: _untext(v) for k, v in meta.metadata.items()}
        except (McapError, EOFError, ValueError, OSError):
            summary = None
    if summary is None:
        info.complete = False
        meta_yaml = Path(path) / "metadata.yaml"
        if meta_yaml.is_file():
            custom = (yaml.safe_load(meta_yaml.read_text())["rosbag2_bagfile_information"].get("custom_data")
                      or {})
            if RUN_INFO in custom:
                info.run_info = json.loads(custom[RUN_INFO])
    if summary is not None and summary.statistics is not None:
        for cid, ch in summary.channels.items():
            n = summary.statistics.channel_message_counts.get(cid, 0)
            if not n:
                continue  # a topic that was subscribed but got nothing: as a streamed count would see it
            info.counts[ch.topic] = n
            schema = summary.schemas.get(ch.schema_id)
            info.types[ch.topic] = schema.name if schema else ""
        return info
    for m in iter_messages(path):
        info.counts[m.topic] = info.counts.get(m.topic, 0) + 1
        info.types[m.topic] = m.msgtype
    return info


def _untext(value: str):
    try:
        return json.loads(value)
    except (json.JSONDecodeError, TypeError):
        return value


def reindex(path: str | os.PathLike) -> dict[str, int]:
    """Rewrite the MCAP of a bag whose recorder was killed (no summary) into a complete file with index and
    summary, keeping every message that was flushed; metadata.yaml gets the recovered counts. What ``ros2 bag
    reindex`` does for rosbag2. Returns the counts per topic."""
    from mcap.writer import Writer

    src = mcap_file(path)
    info = bag_info(path)
    if info.complete:
        return info.counts
    tmp = src.with_suffix(".mcap.reindex")
    schemas: dict[int, int] = {}
    channels: dict[int, int] = {}
    counts: dict[str, int] = {}
    with open(tmp, "wb") as out:
        w = Writer(out)
        w.start(profile="ros2", library="crane_bringup reindex")
        if info.run_info:
            w.add_metadata(RUN_INFO, {k: _text(v) for k, v in info.run_info.items()})
        for schema, channel, message in _records(src, None):
            if schema is not None and schema.id not in schemas:
                schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(channel.topic, channel.message_encoding,
                                                          schemas.get(channel.schema_id, 0), dict(channel.metadata))
            w.add_message(channels[channel.id], log_time=message.log_time, data=message.data,
                          publish_time=message.publish_time, sequence=message.sequence)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        w.finish()
    tmp.replace(src)
    meta_path = Path(path) / "metadata.yaml"
    if meta_path.is_file():
        meta = yaml.safe_load(meta_path.read_text())
        bi = meta["rosbag2_bagfile_information"]
        for entry in bi.get("topics_with_message_count", []):
            entry["message_count"] = counts.get(entry["topic_metadata"]["name"], 0)
        bi["message_count"] = sum(counts.values())
        for f in bi.get("files", []):
            f["message_count"] = bi["message_count"]
        meta_path.write_text(_dump(meta))
    return counts


def copy_bag(src: str | os.PathLike, dst: str | os.PathLike, topics: list[str] | set[str] | None = None,
             compression: str = "zstd", chunk_size: int = 1 << 20) -> dict[str, int]:
    """Copy a bag (optionally only ``topics``) into a new bag directory, recompressed (what ``ros2 bag convert``
    does): messages, log times, schemas and the run information are kept; the offered QoS profiles become the
    defaults (reliable, volatile, depth 10). Returns the counts per topic."""
    info = bag_info(src)
    w = BagWriter(dst, compression=compression, chunk_size=chunk_size, run_info=info.run_info, flush_interval_s=1e9)
    try:
        for m in iter_messages(src, topics):
            if m.topic not in w.topics:
                w.add_topic(m.topic, m.msgtype, schema=m.schema)  # the bytes stay as recorded: so does their schema
            w.write(m.topic, m.data, m.log_time_ns)
    finally:
        w.close()
    return w.counts()
