"""Numeric fields of many messages of a bag at once, as NumPy columns, through the MCAP index.

    columns = read_columns("out/walk_bag", {"/walker/joint_states": ["header.stamp.sec",
                           "header.stamp.nanosec", "position"]}, start_ns=5e9, end_ns=65e9)
    columns["/walker/joint_states"].fields["position"]      # (n, 7) float64

Decoding a message with ``mcap_ros2`` costs 30-200 µs; a 10-minute walker bag holds
4 million. Here a complete MCAP file (summary and message indexes present, as every
rosbag2 MCAP writer and :class:`~.bag_writer.BagWriter` write it) is read chunk by chunk
(only the chunks whose log times overlap ``[start_ns, end_ns]``): each chunk is decompressed
once, the messages of the wanted channels are found from the chunk's message indexes, and
each wanted field is gathered for all of them with one NumPy indexing call. The byte layout
of a field comes from the first message of each payload length (decoded with ``mcap_ros2``;
:func:`.cdr_template.cdr_layout`); a message whose strings or sequence lengths differ
from that first message's is decoded on its own, so the columns are what decoding every
message would give. Memory: the columns asked for and one chunk.

:func:`read_columns` raises :class:`ColumnsUnavailable` for files it cannot read this way
(crash-truncated, no message indexes): read those message by message
(:func:`.bag_reader.read_messages`).
"""

from __future__ import annotations

import os
import struct
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .bag_reader import has_summary, mcap_files
from .cdr_template import cdr_layout, plain_message, resolve_field

_CHUNK_HEAD = struct.Struct("<BQQQQII")  # opcode, length, start, end, uncompressed size, crc, compression length
MAX_LAYOUTS = 16  # per channel and payload length; messages of further layouts are decoded one by one
_MESSAGE_HEAD = 31  # opcode (1), record length (8), channel (2), sequence (4), log time (8), publish time (8)


class ColumnsUnavailable(ValueError):
    """The file cannot be read by its index (truncated, or no message indexes)."""


@dataclass
class Columns:
    """The wanted fields of one topic's messages, in log-time order within the file."""

    topic: str
    type_name: str
    log_time_ns: np.ndarray
    fields: dict[str, np.ndarray]  # path -> (n, count) (count 0: the field was empty)
    layout: np.ndarray  # (n,) index into ``examples`` of the layout of each message
    examples: list[Any]  # one decoded message per layout (strings, names, frame ids)
    last: Any = None  # the last message, decoded

@dataclass
class _Group:
    """Messages of one channel with one payload length: their layout, from the first one."""

    offsets: dict[str, tuple[int, str, int]]
    structure: np.ndarray  # byte offsets of the strings and sequence lengths (not padding)
    reference: np.ndarray  # those bytes in the first message
    example: int  # its index in _Channel.examples


class _Store:
    """Rows appended chunk by chunk into one array allocated for all of them (the message
    indexes give the count): no second copy when done, no heap of small chunk arrays."""

    def __init__(self, capacity: int) -> None:
        self.capacity = capacity
        self.array: np.ndarray | None = None
        self.n = 0

    def append(self, rows: np.ndarray) -> None:
        if self.array is None:
            self.array = np.empty((max(self.capacity, len(rows)), *rows.shape[1:]), dtype=rows.dtype)
        if rows.shape[1:] != self.array.shape[1:]:
            raise ColumnsUnavailable(f"field of {rows.shape[1:]} elements after {self.array.shape[1:]}")
        if self.n + len(rows) > len(self.array):
            self.array = np.concatenate((self.array[: self.n], rows))
        else:
            self.array[self.n : self.n + len(rows)] = rows
        self.n += len(rows)

    def result(self) -> np.ndarray:
        out = self.array[: self.n]
        return out.copy() if self.n < len(self.array) // 2 else out


@dataclass
class _Channel:
    topic: str
    type_name: str
    paths: list[str]
    decode: Callable[[bytes], Any]
    capacity: int = 0
    groups: dict[int, list[_Group | None]] = field(default_factory=dict)  # by payload length
    stores: dict[str, _Store] = field(default_factory=dict)  # paths, "" = log times, "#" = layouts
    examples: list[Any] = field(default_factory=list)
    last_data: bytes | None = None

    def store(self, key: str) -> _Store:
        if key not in self.stores:
            self.stores[key] = _Store(self.capacity)
        return self.stores[key]


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == "zstd":
        import zstandard

        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == "lz4":
        import lz4.frame

        return lz4.frame.decompress(data)
    if compression == "":
        return data
    raise ColumnsUnavailable(f"unknown chunk compression {compression!r}")


def read_columns(
    bag: str | os.PathLike[str],
    wanted: dict[str, Iterable[str]],
    *,
    start_ns: float | None = None,
    end_ns: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> dict[str, Columns]:
    """``wanted``: topic → numeric field paths (as in :class:`.cdr_template.CdrTemplate`).

    Messages logged outside ``[start_ns, end_ns]`` may be left out (whole chunks are
    skipped; filter the rows yourself). ``progress(fraction)`` is called after each chunk.
    Topics absent from the bag are absent from the result.
    """
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    files = mcap_files(bag)
    if not files or not all(has_summary(f) for f in files):
        raise ColumnsUnavailable(f"{bag}: not a complete MCAP bag")
    channels: dict[tuple[int, int], _Channel] = {}
    plans = []
    factory = DecoderFactory()
    for n, path in enumerate(files):
        with open(path, "rb") as stream:
            summary = make_reader(stream).get_summary()
        for cid, ch in summary.channels.items():
            if ch.topic not in wanted:
                continue
            schema = summary.schemas.get(ch.schema_id)
            decoder = factory.decoder_for(ch.message_encoding, schema)
            if schema is None or decoder is None:
                continue
            channels[(n, cid)] = _Channel(ch.topic, schema.name, list(wanted[ch.topic]), decoder)
        chunks = [c for c in summary.chunk_indexes
                  if (start_ns is None or c.message_end_time >= start_ns)
                  and (end_ns is None or c.message_start_time <= end_ns)]
        if any(not c.message_index_offsets for c in chunks):
            raise ColumnsUnavailable(f"{path}: chunks without message indexes")
        for c in chunks:  # message counts per channel from the index offsets (15 + 16 n bytes each)
            ends = sorted(c.message_index_offsets.values()) + [min(c.message_index_offsets.values())
                                                                  + c.message_index_length]
            for cid, at in c.message_index_offsets.items():
                if (n, cid) in channels:
                    following = ends[ends.index(at) + 1]
                    channels[(n, cid)].capacity += max(0, (following - at - 15) // 16)
        plans.append((n, path, sorted(chunks, key=lambda c: c.chunk_start_offset)))
    total = sum(len(c) for _, _, c in plans) or 1
    done = 0
    for n, path, chunks in plans:
        with open(path, "rb") as stream:
            for index in chunks:
                _read_chunk(stream, index, n, channels)
                done += 1
                if progress is not None:
                    progress(done / total)
    out: dict[str, Columns] = {}
    for ch in channels.values():
        if ch.last_data is None:
            continue
        times = ch.stores.pop("").result()
        # several files (or chunks out of order): log-time order; else no copy
        order = None if np.all(times[1:] >= times[:-1]) else np.argsort(times, kind="stable")
        fields = {}
        for p in ch.paths:
            column = ch.stores.pop(p).result()
            fields[p] = column if order is None else column[order]
        layouts = ch.stores.pop("#").result()
        col = Columns(ch.topic, ch.type_name, times if order is None else times[order], fields,
                      layouts if order is None else layouts[order], ch.examples, ch.decode(ch.last_data))
        if ch.topic in out:  # the same topic in several files
            raise ColumnsUnavailable(f"{bag}: {ch.topic} in several files")
        out[ch.topic] = col
    return out


def _read_chunk(stream: Any, index: Any, n: int, channels: dict[tuple[int, int], _Channel]) -> None:
    wanted = [(cid, channels[(n, cid)]) for cid in index.message_index_offsets if (n, cid) in channels]
    if not wanted:
        return
    stream.seek(index.chunk_start_offset)
    raw = stream.read(index.chunk_length)
    _, _, _, _, size, _, name_length = _CHUNK_HEAD.unpack_from(raw)
    at = _CHUNK_HEAD.size
    compression = raw[at : at + name_length].decode()
    at += name_length
    (data_length,) = struct.unpack_from("<Q", raw, at)
    chunk = np.frombuffer(_decompress(compression, raw[at + 8 : at + 8 + data_length], size), dtype=np.uint8)
    first_index = min(index.message_index_offsets.values())
    stream.seek(first_index)
    indexes = stream.read(index.message_index_length)
    for cid, ch in wanted:
        at = index.message_index_offsets[cid] - first_index
        (records_length,) = struct.unpack_from("<I", indexes, at + 11)
        entries = np.frombuffer(indexes, dtype="<u8", count=records_length // 8, offset=at + 15).reshape(-1, 2)
        if not len(entries):
            continue
        offsets = entries[:, 1].astype(np.int64)
        lengths = _gather(chunk, offsets + 1, "<u8", 1)[:, 0].astype(np.int64) - 22
        payload = offsets + _MESSAGE_HEAD
        ch.store("").append(entries[:, 0].astype(np.int64))
        values = {p: [] for p in ch.paths}
        layout = np.zeros(len(entries), dtype=np.int64)
        for length in np.unique(lengths).tolist():
            remaining = np.flatnonzero(lengths == length)
            known = ch.groups.setdefault(length, [])
            n_known = 0
            while len(remaining):
                if n_known == len(known):  # a layout not seen yet: from the first such message
                    if len(known) >= MAX_LAYOUTS:
                        break
                    start = payload[remaining[0]]
                    known.append(_layout_of(ch, chunk[start : start + length].tobytes()))
                group = known[n_known]
                n_known += 1
                if group is None:
                    continue
                messages = _rows(chunk, payload[remaining], length)  # (n, length) bytes, one copy
                match = (messages[:, group.structure] == group.reference).all(axis=1)
                rows_of_group = remaining[match]
                remaining = remaining[~match]
                if not len(rows_of_group):
                    continue
                layout[rows_of_group] = group.example
                all_match = len(rows_of_group) == len(match)
                for p in ch.paths:
                    offset, dtype, count = group.offsets[p]
                    size = np.dtype(dtype).itemsize * count
                    column = np.ascontiguousarray(messages[:, offset : offset + size] if all_match
                                                  else messages[match, offset : offset + size])
                    values[p].append((rows_of_group, column.view(dtype).reshape(len(rows_of_group), count)))
            for i in remaining.tolist():  # decoded on its own
                decoded = ch.decode(chunk[payload[i] : payload[i] + lengths[i]].tobytes())
                message = plain_message(decoded)
                ch.examples.append(decoded)
                layout[i] = len(ch.examples) - 1
                for p in ch.paths:
                    values[p].append((np.array([i]), _value_of(message, p)))
        for p in ch.paths:
            parts = values[p]
            if len(parts) == 1 and len(parts[0][0]) == len(entries):  # one layout in the chunk
                ch.store(p).append(parts[0][1])
                continue
            width = max((v.shape[1] for _, v in parts), default=0)
            dtype = next((v.dtype for _, v in parts if v.size), np.float64)
            column = np.full((len(entries), width), np.nan if dtype.kind == "f" else 0, dtype=dtype)
            for at_rows, v in parts:
                if v.shape[1] == width:
                    column[at_rows] = v
            ch.store(p).append(column)
        ch.store("#").append(layout)
        ch.last_data = chunk[payload[-1] : payload[-1] + lengths[-1]].tobytes()


def _rows(chunk: np.ndarray, starts: np.ndarray, width: int) -> np.ndarray:
    """(n, width) bytes of ``chunk`` from each of ``starts``: one row index per message
    (a strided view of overlapping windows), not one index per byte."""
    return np.lib.stride_tricks.as_strided(chunk, shape=(len(chunk) - width + 1, width), strides=(1, 1),
                                           writeable=False)[starts]


def _gather(chunk: np.ndarray, starts: np.ndarray, dtype: str, count: int) -> np.ndarray:
    """(n, count) values of ``dtype`` at byte offsets ``starts`` of ``chunk``."""
    return _rows(chunk, starts, np.dtype(dtype).itemsize * count).view(dtype).reshape(len(starts), count)


def _value_of(message: Any, path: str) -> np.ndarray:
    try:
        owner, leaf = resolve_field(message, path)
        value = owner[leaf]
    except (KeyError, IndexError, TypeError):  # not in this message (e.g. an empty sequence)
        return np.full((1, 1), np.nan)
    return np.atleast_1d(np.asarray(value))[None, :]


def _layout_of(ch: _Channel, data: bytes) -> _Group | None:
    """The layout of a channel's messages of this length, from one of them (None: decode all)."""
    try:
        decoded = ch.decode(data)
        layout = cdr_layout(ch.type_name, plain_message(decoded))
    except (TypeError, KeyError, ValueError, IndexError):
        return None
    if layout.size != len(data) or any(p not in layout.fields for p in ch.paths):
        return None
    structure = np.array(layout.structure, dtype=np.intp)
    ch.examples.append(decoded)
    return _Group({p: layout.fields[p] for p in ch.paths}, structure,
                  np.frombuffer(data, dtype=np.uint8)[structure], len(ch.examples) - 1)


def stamp_ns(columns: Columns, prefix: str = "header.stamp") -> np.ndarray:
    """Integer ns of a builtin_interfaces/Time read as ``prefix``.sec and ``prefix``.nanosec."""
    sec = columns.fields[prefix + ".sec"][:, 0].astype(np.int64)
    return sec * 1_000_000_000 + columns.fields[prefix + ".nanosec"][:, 0].astype(np.int64)

