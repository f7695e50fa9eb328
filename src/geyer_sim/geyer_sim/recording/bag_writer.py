"""Write a rosbag2 bag directory (``metadata.yaml`` + one ``.mcap``) without ROS.

The layout mirrors ``ros2 bag record -s mcap`` (rosbag2 SequentialWriter + the
MCAP storage plugin):

* ``<bag>/`` must not exist (rosbag2 refuses to overwrite an existing bag);
  the data file is ``<bag>/<basename>_0.mcap``;
* MCAP profile ``ros2``; one schema per message type (name ``pkg/msg/Name``,
  encoding ``ros2msg``, the complete definition of :mod:`.schemas`); one
  channel per topic (message encoding ``cdr``) with the metadata keys
  ``offered_qos_profiles`` (YAML string) and ``topic_type_hash``
  (``RIHS01_...`` or ``""``); messages with ``log_time`` = receive time,
  ``publish_time`` = send time, ``sequence`` 0;
* chunked, zstd/lz4/uncompressed; at close a ``rosbag2`` metadata record
  (``serialized_metadata``), the summary and footer, then ``metadata.yaml``.

Many messages at once: :meth:`BagWriter.write_records` takes a run of framed MCAP message
records (rows of them built with NumPy by the headless recorder, :class:`RecordRows`) and
appends them to the open chunk in one call, with the same chunk boundaries, message indexes and
statistics as one :meth:`BagWriter.write` per message: the file is byte for byte the same
(``tests/test_recording_rows.py``), at ≈ 0.3 µs per message instead of ≈ 8 µs. (It fills
the chunk of ``mcap.writer.Writer`` through that class's private attributes: the version of
``mcap`` is pinned in requirements.txt, and the test compares against the public path.)

Crash safety: the open chunk is finished and the file flushed at least every
``flush_period_s`` (by ``write`` and by a background thread while writing
stalls), so after SIGKILL everything up to the last flush is in the file and
:func:`.bag_reader.recover` can rebuild a complete bag.  ``close`` is idempotent
and safe to call from a signal handler (see :mod:`.signals`).
"""

from __future__ import annotations

import errno
import os
import struct
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from mcap.opcode import Opcode
from mcap.records import MessageIndex
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from .. import __version__
from .cdr_template import message_encoder
from .metadata import BagMetadata, TopicRecord, write_metadata
from .qos import QosProfile, parse_qos_profiles, serialize_qos_profiles
from .schemas import SCHEMA_ENCODING, full_message_definition
from .type_hash import type_description_hash

MCAP_PROFILE = "ros2"
MESSAGE_ENCODING = "cdr"
DEFAULT_CHUNK_SIZE_BYTES = 768 * 1024
"""The MCAP C++ writer's default chunk size, which rosbag2 uses."""
DEFAULT_FLUSH_PERIOD_S = 0.5
DEFAULT_ROS_DISTRO = "kilted"

_COMPRESSION = {
    "zstd": CompressionType.ZSTD,
    "lz4": CompressionType.LZ4,
    "none": CompressionType.NONE,
}
#: The ``compression`` names BagWriter accepts (the default first).
COMPRESSIONS = tuple(_COMPRESSION)


@dataclass
class _Topic:
    record: TopicRecord
    channel_id: int
    encoder: Callable[[Any], bytes] | None = None


class BagWriter:
    """Writer of one rosbag2 MCAP bag directory.

    :param path: bag directory to create; must not exist.
    :param compression: chunk compression, ``"zstd"``, ``"lz4"`` or ``"none"``.
    :param chunk_size_bytes: a chunk is finished once it holds this many bytes.
    :param flush_period_s: a non-empty chunk is finished and the file flushed at
        least this often (wall clock); ``None`` disables time-based flushing.
    :param fsync: also ``os.fsync`` at each flush (survives power loss, not only
        process death; costs I/O).
    :param ros_distro: stored in the metadata; default ``$ROS_DISTRO`` or ``kilted``.
    :param custom_data: ``custom_data`` key/value strings of metadata.yaml.
    :param background_flush: run a daemon thread that flushes while no
        messages arrive, so a stalled producer still loses at most one period.
    """

    def __init__(
        self,
        path: str | os.PathLike[str],
        *,
        compression: str = "zstd",
        chunk_size_bytes: int = DEFAULT_CHUNK_SIZE_BYTES,
        flush_period_s: float | None = DEFAULT_FLUSH_PERIOD_S,
        fsync: bool = False,
        ros_distro: str | None = None,
        custom_data: dict[str, str] | None = None,
        background_flush: bool = True,
    ) -> None:
        if compression not in _COMPRESSION:
            raise ValueError(f"compression must be one of {sorted(_COMPRESSION)}, not {compression!r}")
        if flush_period_s is not None and flush_period_s <= 0:
            raise ValueError("flush_period_s must be positive or None")
        self.path = Path(path)
        if self.path.exists():
            raise FileExistsError(
                errno.EEXIST,
                f"Bag directory already exists ({self.path}), can't overwrite existing bag",
                str(self.path),
            )
        os.makedirs(self.path)
        self.mcap_path = self.path / f"{self.path.resolve().name}_0.mcap"
        self.compression = compression
        self.flush_period_s = flush_period_s
        self.fsync = fsync
        self._metadata = BagMetadata(
            relative_file_path=self.mcap_path.name,
            ros_distro=ros_distro if ros_distro is not None
            else (os.environ.get("ROS_DISTRO") or DEFAULT_ROS_DISTRO),
            custom_data=dict(custom_data or {}),
        )
        self._stream = open(self.mcap_path, "wb")  # noqa: SIM115 - closed by close()
        self._mcap = McapWriter(
            self._stream,
            chunk_size=chunk_size_bytes,
            compression=_COMPRESSION[compression],
        )
        self._mcap.start(profile=MCAP_PROFILE, library=f"geyer_sim.recording {__version__}")
        self._schema_ids: dict[str, int] = {}
        self._topics: dict[str, _Topic] = {}
        self._first_time_ns: int | None = None
        self._last_time_ns: int | None = None
        self._unflushed = False
        self._last_flush_s = time.monotonic()
        self._closed = False
        self._lock = threading.RLock()
        self._busy_thread: int | None = None
        self._deferred: list[Callable[[], None]] = []
        self._stop_flusher = threading.Event()
        self._flusher: threading.Thread | None = None
        if background_flush and flush_period_s is not None:
            self._flusher = threading.Thread(
                target=self._flush_loop, name=f"BagWriter flush {self.path.name}", daemon=True
            )
            self._flusher.start()

    # ------------------------------------------------------------------ topics
    def add_topic(
        self,
        name: str,
        type_name: str,
        qos_profiles: str | list[QosProfile] | None = None,
        *,
        type_hash: str | None = None,
        message_definition: str | None = None,
    ) -> None:
        """Register a topic before writing to it.

        :param name: topic name, e.g. ``/joint_states``.
        :param type_name: ``pkg/msg/Name``.
        :param qos_profiles: offered QoS profiles: the rosbag2 YAML string (as
            found in an MCAP channel's ``offered_qos_profiles``), a list of
            :class:`QosProfile`, or None for one default profile.
        :param type_hash: ``RIHS01_...``; default: computed from the ``.msg``
            files (``""`` if they are unavailable, as rosbag2 does without a hash).
        :param message_definition: complete ``ros2msg`` text; default: built
            from the ``.msg`` files like rosbag2.
        """
        with self._locked():
            self._check_open()
            if name in self._topics:
                raise ValueError(f"topic {name!r} already added")
            if qos_profiles is None:
                qos_profiles = [QosProfile()]
            if isinstance(qos_profiles, str):
                qos_text = qos_profiles
                qos_list = parse_qos_profiles(qos_text)
            else:
                qos_text = serialize_qos_profiles(list(qos_profiles))
                qos_list = [profile.to_dict() for profile in qos_profiles]
            if type_hash is None:
                type_hash = type_description_hash(type_name)
            schema_id = self._schema_ids.get(type_name)
            if schema_id is None:
                text = message_definition if message_definition is not None \
                    else full_message_definition(type_name)
                schema_id = self._mcap.register_schema(
                    name=type_name, encoding=SCHEMA_ENCODING, data=text.encode("utf-8")
                )
                self._schema_ids[type_name] = schema_id
            channel_id = self._mcap.register_channel(
                topic=name,
                message_encoding=MESSAGE_ENCODING,
                schema_id=schema_id,
                metadata={"offered_qos_profiles": qos_text, "topic_type_hash": type_hash},
            )
            record = TopicRecord(
                name=name, type=type_name, offered_qos_profiles=qos_list,
                type_description_hash=type_hash,
            )
            self._topics[name] = _Topic(record=record, channel_id=channel_id)
            self._metadata.topics.append(record)
            self._unflushed = True

    def update_custom_data(self, custom_data: dict[str, str]) -> None:
        """Set ``custom_data`` entries of metadata.yaml (written at close)."""
        self._metadata.custom_data.update(custom_data)

    @property
    def topics(self) -> dict[str, str]:
        """Registered topics: name -> type."""
        return {name: topic.record.type for name, topic in self._topics.items()}

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages written so far per topic."""
        return {name: topic.record.message_count for name, topic in self._topics.items()}

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has completed."""
        return self._closed

    # ---------------------------------------------------------------- messages
    def write(
        self,
        topic: str,
        timestamp_ns: int,
        cdr_bytes: bytes,
        *,
        publish_time_ns: int | None = None,
    ) -> None:
        """Write one serialized (CDR) message.

        :param timestamp_ns: receive time (rosbag2 ``recv_timestamp``, MCAP log time).
        :param publish_time_ns: send time (MCAP publish time); default ``timestamp_ns``.
        """
        if timestamp_ns < 0:
            raise ValueError(f"timestamp_ns must be >= 0, got {timestamp_ns}")
        with self._locked():
            self._check_open()
            entry = self._topics.get(topic)
            if entry is None:
                raise KeyError(f"unknown topic {topic!r}; call add_topic first")
            self._mcap.add_message(
                channel_id=entry.channel_id,
                log_time=int(timestamp_ns),
                data=bytes(cdr_bytes),
                publish_time=int(timestamp_ns if publish_time_ns is None else publish_time_ns),
                sequence=0,
            )
            entry.record.message_count += 1
            if self._first_time_ns is None or timestamp_ns < self._first_time_ns:
                self._first_time_ns = int(timestamp_ns)
            if self._last_time_ns is None or timestamp_ns > self._last_time_ns:
                self._last_time_ns = int(timestamp_ns)
            self._unflushed = True
            if self._flush_due():
                self._flush_locked()

    def channel_id(self, topic: str) -> int:
        """The MCAP channel id of a registered topic."""
        entry = self._topics.get(topic)
        if entry is None:
            raise KeyError(f"unknown topic {topic!r}; call add_topic first")
        return entry.channel_id

    def write_records(self, data: bytes, lengths: np.ndarray, channels: np.ndarray, times: np.ndarray) -> None:
        """Write MCAP message records framed by :func:`frame_record` or :class:`RecordRows`
        (``data``: their bytes one after the other; ``lengths``, ``channels``, ``times``: per
        record, log time = publish time). The same file as one :meth:`write` per record."""
        if not len(lengths):
            return
        t_min, t_max = int(times.min()), int(times.max())
        if t_min < 0:
            raise ValueError(f"timestamp_ns must be >= 0, got {t_min}")
        with self._locked():
            self._check_open()
            self._append_records(data, np.cumsum(lengths), channels, times)
            self._first_time_ns = t_min if self._first_time_ns is None else min(self._first_time_ns, t_min)
            self._last_time_ns = t_max if self._last_time_ns is None else max(self._last_time_ns, t_max)
            counts = np.bincount(channels)
            for entry in self._topics.values():
                if entry.channel_id < len(counts):
                    entry.record.message_count += int(counts[entry.channel_id])
            self._unflushed = True
            if self._flush_due():
                self._flush_locked()

    def _append_records(self, data: bytes, ends: np.ndarray, channels: np.ndarray, times: np.ndarray) -> None:
        """Append framed message records to the open chunk(s), as ``Writer.add_message`` would
        one by one: a chunk is finished after the first record that takes it past the chunk
        size; message indexes and statistics as that method keeps them."""
        mcap = self._mcap
        chunk = mcap._Writer__chunk_builder
        stats = mcap._Writer__statistics
        chunk_size = mcap._Writer__chunk_size
        starts = ends - np.diff(ends, prepend=0)
        i, total = 0, len(ends)
        while i < total:
            base = chunk.count
            over = np.flatnonzero(base + ends[i:] - starts[i] > chunk_size)
            j = i + (int(over[0]) + 1 if len(over) else total - i)  # records i .. j-1 go here
            chunk.record_writer._buffer.write(data[int(starts[i]) : int(ends[j - 1])])
            t = times[i:j]
            t_min, t_max = int(t.min()), int(t.max())
            chunk.message_start_time = t_min if chunk.num_messages == 0 else min(chunk.message_start_time, t_min)
            chunk.message_end_time = max(chunk.message_end_time, t_max)
            chunk.num_messages += j - i
            entries = np.empty((j - i, 2), dtype="<u8")
            entries[:, 0] = t
            entries[:, 1] = base + starts[i:j] - starts[i]
            piece = channels[i:j]
            channel_ids, first = np.unique(piece, return_index=True)
            for channel in channel_ids[np.argsort(first)].tolist():  # the index order: first use
                at = piece == channel
                index = chunk.message_indices.get(channel)
                if not isinstance(index, _MessageIndexRecords):
                    index = _MessageIndexRecords(channel, _IndexEntries(index.records if index else ()))
                    chunk.message_indices[channel] = index
                index.records.add(entries[at])
                stats.channel_message_counts[channel] += int(np.count_nonzero(at))
            stats.message_start_time = t_min if stats.message_count == 0 else min(stats.message_start_time, t_min)
            stats.message_end_time = max(stats.message_end_time, t_max)
            stats.message_count += j - i
            if len(over):
                mcap._Writer__finalize_chunk()
            i = j

    def write_message(
        self, topic: str, timestamp_ns: int, message: Any, *, publish_time_ns: int | None = None
    ) -> None:
        """Serialize ``message`` (a dict or an object with the fields as attributes) and write it.

        Serialization uses mcap_ros2's CDR encoder generated from the topic's
        schema text; nested messages may be dicts too, missing fields take
        their default values.
        """
        entry = self._topics.get(topic)
        if entry is None:
            raise KeyError(f"unknown topic {topic!r}; call add_topic first")
        if entry.encoder is None:
            entry.encoder = _make_encoder(entry.record.type, self._schema_text(entry.record.type))
        self.write(topic, timestamp_ns, entry.encoder(message), publish_time_ns=publish_time_ns)

    def _schema_text(self, type_name: str) -> str:
        return full_message_definition(type_name)

    # ------------------------------------------------------------------ flush
    def flush(self) -> None:
        """Finish the open chunk and flush the file now."""
        with self._locked():
            if not self._closed:
                self._flush_locked()

    def _flush_due(self) -> bool:
        return (
            self.flush_period_s is not None
            and time.monotonic() - self._last_flush_s >= self.flush_period_s
        )

    def _flush_locked(self) -> None:
        self._mcap.flush()
        if self.fsync:
            os.fsync(self._stream.fileno())
        self._unflushed = False
        self._last_flush_s = time.monotonic()

    def _flush_loop(self) -> None:
        period_s = float(self.flush_period_s or DEFAULT_FLUSH_PERIOD_S)
        while not self._stop_flusher.wait(period_s / 2):
            with self._lock:
                if self._closed:
                    return
                if self._unflushed and self._flush_due():
                    self._flush_locked()

    # ------------------------------------------------------------------ close
    def close(self) -> None:
        """Write the MCAP summary and footer, then ``metadata.yaml``.  Idempotent.

        Called from a signal handler that interrupted this writer in the same
        thread, the close is deferred until the interrupted call returns.
        """
        if self._closed:
            return
        if self.defer_if_busy(lambda: None):
            return  # a signal handler interrupted a write: close when it returns
        self._stop_flusher.set()
        with self._locked():
            if self._closed:
                return
            self._metadata.starting_time_ns = self._first_time_ns or 0
            self._metadata.duration_ns = (
                0 if self._first_time_ns is None else self._last_time_ns - self._first_time_ns
            )
            try:
                self._mcap.add_metadata(
                    "rosbag2", {"serialized_metadata": self._metadata.serialized()}
                )
                self._mcap.finish()
                self._stream.flush()
                os.fsync(self._stream.fileno())
            finally:
                self._stream.close()
                self._closed = True
            write_metadata(self.path, self._metadata)
        if self._flusher is not None and self._flusher is not threading.current_thread():
            self._flusher.join(timeout=5.0)

    def defer_if_busy(self, callback: Callable[[], None]) -> bool:
        """If this thread is inside a writer call, run ``callback`` when it returns.

        For signal handlers: returns True (and defers) when the handler
        interrupted this writer, False when the caller may act now.
        """
        if self._busy_thread == threading.get_ident():
            self._deferred.append(callback)
            return True
        return False

    def _check_open(self) -> None:
        if self._closed:
            raise ValueError(f"bag writer for {self.path} is closed")

    def _locked(self) -> _BusySection:
        return _BusySection(self)

    def __enter__(self) -> BagWriter:  # noqa: PYI034 - Python 3.10 has no typing.Self
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def __del__(self) -> None:
        # Best effort for writers that were never closed: at least flush data.
        try:
            if not self._closed and not self._stream.closed:
                self._stream.flush()
        except Exception:  # noqa: BLE001, S110 - never raise from __del__
            pass


class _BusySection:
    """Lock the writer and mark this thread busy; run deferred callbacks on the way out."""

    def __init__(self, writer: BagWriter) -> None:
        self._writer = writer
        self._outermost = False

    def __enter__(self) -> None:
        writer = self._writer
        writer._lock.acquire()
        self._outermost = writer._busy_thread is None
        writer._busy_thread = threading.get_ident()

    def __exit__(self, *exc_info: object) -> None:
        writer = self._writer
        if self._outermost:
            writer._busy_thread = None
        writer._lock.release()
        if self._outermost and writer._deferred:
            callbacks, writer._deferred = writer._deferred, []
            writer.close()
            for callback in callbacks:
                callback()


MESSAGE_RECORD = struct.Struct("<BQHIQQ")
"""MCAP Message record up to its data: opcode, record length, channel id, sequence, log
time, publish time (31 bytes)."""


def frame_record(channel_id: int, time_ns: int, payload: bytes) -> bytes:
    """One MCAP message record (log time = publish time = ``time_ns``, sequence 0)."""
    return MESSAGE_RECORD.pack(Opcode.MESSAGE, MESSAGE_RECORD.size - 9 + len(payload), channel_id, 0,
                               time_ns, time_ns) + payload


class RecordRows:
    """Rows of MCAP message records: per row one record per entry, fixed payload lengths.

    :param writer: the bag (channel ids of the topics).
    :param entries: (topic, payload template bytes) per record of a row, in write order.

    ``block(n)`` gives n rows holding the templates; write payload numbers through
    ``payload(block, j)`` ((n, payload length) uint8 views) and the rows' times with
    ``set_times``; ``records`` turns them into the arguments of :meth:`BagWriter.write_records`.
    """

    def __init__(self, writer: BagWriter, entries: Sequence[tuple[str, bytes]]) -> None:
        row = bytearray()
        slices, lengths, channels, times = [], [], [], []
        for topic, payload in entries:
            channel = writer.channel_id(topic)
            start = len(row)
            row += frame_record(channel, 0, payload)
            times.append(start + 15)
            slices.append(slice(start + MESSAGE_RECORD.size, len(row)))
            lengths.append(len(row) - start)
            channels.append(channel)
        self.template = np.frombuffer(bytes(row), dtype=np.uint8)
        self.payload_slices = slices
        self.record_lengths = np.array(lengths, dtype=np.int64)
        self.channel_ids = np.array(channels, dtype=np.int64)
        #: byte column of each record's log time (publish time follows it)
        self.time_columns = times

    def block(self, n: int) -> np.ndarray:
        return np.tile(self.template, (n, 1))

    def payload(self, block: np.ndarray, j: int) -> np.ndarray:
        return block[:, self.payload_slices[j]]

    def set_times(self, block: np.ndarray, time_ns: np.ndarray) -> None:
        """Log time = publish time = ``time_ns`` (n,) for every record of each row."""
        raw = np.ascontiguousarray(time_ns, dtype="<u8").view(np.uint8).reshape(-1, 8)
        both = np.concatenate((raw, raw), axis=1)
        for at in self.time_columns:
            block[:, at : at + 16] = both

    def records(
        self, block: np.ndarray, time_ns: np.ndarray, present: np.ndarray | None = None
    ) -> tuple[bytes, np.ndarray, np.ndarray, np.ndarray]:
        """(data, lengths, channels, times) of the rows' records in row order: all, or
        where ``present`` ((n, entries) bool) is true."""
        n, k = block.shape[0], len(self.channel_ids)
        lengths = np.tile(self.record_lengths, n)
        channels = np.tile(self.channel_ids, n)
        times = np.repeat(np.asarray(time_ns, dtype=np.int64), k)
        if present is None:
            return block.tobytes(), lengths, channels, times
        mask = np.asarray(present, dtype=bool).ravel()
        data = block.reshape(-1)[np.repeat(mask, lengths)].tobytes()
        return data, lengths[mask], channels[mask], times[mask]


class _IndexEntries:
    """A message index's (log time, offset) entries: tuples appended one by one (mcap's
    ``ChunkBuilder``) and (n, 2) arrays added at once, in order."""

    def __init__(self, entries: Sequence[tuple[int, int]] = ()) -> None:
        self._parts: list[np.ndarray] = []
        self._pending: list[tuple[int, int]] = list(entries)

    def append(self, entry: tuple[int, int]) -> None:
        self._pending.append(entry)

    def add(self, entries: np.ndarray) -> None:
        self._settle()
        self._parts.append(entries)

    def _settle(self) -> None:
        if self._pending:
            self._parts.append(np.array(self._pending, dtype="<u8").reshape(-1, 2))
            self._pending = []

    def to_bytes(self) -> bytes:
        self._settle()
        return b"".join(part.astype("<u8", copy=False).tobytes() for part in self._parts)

    def __len__(self) -> int:
        return sum(len(p) for p in self._parts) + len(self._pending)


class _MessageIndexRecords(MessageIndex):
    """A chunk's message index written in one call (mcap writes it entry by entry)."""

    def write(self, stream: Any) -> None:
        stream.start_record(Opcode.MESSAGE_INDEX)
        stream.write2(self.channel_id)
        stream.write4(len(self.records) * 16)
        stream.write(self.records.to_bytes())
        stream.finish_record()


def _make_encoder(type_name: str, schema_text: str) -> Callable[[Any], bytes]:
    """CDR encoder of ``type_name`` from its complete ``ros2msg`` definition (mcap_ros2)."""
    if schema_text == full_message_definition(type_name):
        return message_encoder(type_name)  # one per process and type
    from mcap_ros2._dynamic import serialize_dynamic

    return serialize_dynamic(type_name, schema_text)[type_name]
