"""Many messages through rosbags' MCAP storage at once, as its one-by-one calls would do them.

rosbags (0.11.9, pinned) builds each message record and index entry in Python, per
``Writer.write`` call, which bounds the offline replay's tens of thousands of messages at about
4 us each. This builds the same records with numpy, closes chunks where rosbags would (after
the message that takes a chunk past 1 MiB) with their message indexes written whole, and leaves
the writer's storage as its own writes would (the last chunk pending, entries as rosbags keeps
them), so that later writes and ``close`` go on as usual. A test holds the file byte for byte
equal to the one ``Writer.write`` writes message by message. Reading a channel whole
(``channel_messages``) goes through the chunks' message indexes the same way, in the order
rosbags' reader yields the messages.
"""

from collections import defaultdict
from io import BytesIO

import numpy as np
from rosbags.rosbag2.storage_mcap import (
    decompress, deserialize_uint32, McapReader, McapWriter, PendingChunk, read_exact,
    write_record, write_string, write_uint16, write_uint32, write_uint64)

CHUNK_BYTES = 2**20  # rosbags closes a chunk once it holds more than this
# A message record: opcode 0x05, length, channel id, sequence (0), log and publish time.
MESSAGE = np.dtype([('opcode', 'u1'), ('length', '<u8'), ('channel', '<u2'),
                    ('sequence', '<u4'), ('log_time', '<u8'), ('publish_time', '<u8')])
MESSAGE_FIELDS = MESSAGE.itemsize - 9  # all but the opcode and the length itself
# A message index entry: log time and the record's offset in the uncompressed chunk.
INDEX_ENTRY = np.dtype([('log_time', '<u8'), ('offset', '<u8')])


def supports(writer) -> bool:
    """Return whether ``writer`` (an open rosbags Writer) stores MCAP without compression."""
    storage = writer.storage
    return isinstance(storage, McapWriter) and storage.compression == ''


def interleaved(batches) -> tuple:
    """Return the message records of ``batches`` in write order, and their channels, times, sizes.

    Each batch is ``(channel id, rows (N, size) uint8, log_ns (N,), order (N,))``; messages go
    sorted by order, then by batch (one message per order value and batch). The batches with a
    message at every order value fill a table of a row per order value, read row by row; the
    others' records are inserted where they belong.
    """
    keys = np.unique(np.concatenate([np.asarray(b[3]) for b in batches]))
    dense = [len(b[1]) == keys.size for b in batches]
    widths = np.array([MESSAGE.itemsize + b[1].shape[1] for b in batches])
    offsets = np.concatenate([[0], np.cumsum(np.where(dense, widths, 0))])  # dense, before
    table = np.empty((keys.size, offsets[-1]), dtype=np.uint8)
    channels = np.empty((keys.size, sum(dense)), dtype=np.uint16)
    log_ns = np.empty(channels.shape, dtype=np.uint64)
    inserted = []  # (row, batch, records, channel, log times)
    for column, (channel, rows, times, order) in enumerate(batches):
        at = slice(None) if np.array_equal(order, keys) else np.searchsorted(keys, order)
        records = _records(channel, rows, times)
        if dense[column]:
            table[at, offsets[column]:offsets[column + 1]] = records
            channels[at, sum(dense[:column])], log_ns[at, sum(dense[:column])] = channel, times
        else:
            inserted += [(row, column, record, channel, time)
                         for row, record, time in zip(np.atleast_1d(np.arange(keys.size)[at]),
                                                      records, np.asarray(times))]
    sizes = np.broadcast_to(widths[dense], channels.shape).reshape(-1)
    if not inserted:
        return table.reshape(-1), channels.reshape(-1), log_ns.reshape(-1), sizes
    inserted.sort(key=lambda item: item[:2])
    rows, columns, records, extra_channels, extra_times = zip(*inserted)
    rows, columns = np.array(rows), np.array(columns)
    before = np.cumsum(dense)[columns] - np.array(dense)[columns]  # dense batches before
    at_byte = rows * offsets[-1] + offsets[columns]
    at_message = rows * channels.shape[1] + before
    pieces = np.split(table.reshape(-1), at_byte)
    stream = [None] * (2 * len(pieces) - 1)
    stream[0::2], stream[1::2] = pieces, records
    return (np.concatenate(stream), np.insert(channels.reshape(-1), at_message, extra_channels),
            np.insert(log_ns.reshape(-1), at_message, extra_times),
            np.insert(sizes, at_message, widths[columns]))


def _records(channel: int, rows: np.ndarray, log_ns) -> np.ndarray:
    """Return the message records (N, header + size) of one channel's serialized rows."""
    headers = np.zeros(len(rows), dtype=MESSAGE)
    headers['opcode'] = 0x05
    headers['length'] = rows.shape[1] + MESSAGE_FIELDS
    headers['channel'] = channel
    headers['log_time'] = headers['publish_time'] = log_ns
    records = np.empty((len(rows), MESSAGE.itemsize + rows.shape[1]), dtype=np.uint8)
    records[:, :MESSAGE.itemsize] = headers.view(np.uint8).reshape(len(rows), -1)
    records[:, MESSAGE.itemsize:] = rows
    return records


def write_records(writer, records: np.ndarray, channels, log_ns, sizes) -> None:
    """Append message records (``interleaved``) to ``writer`` as ``writer.write`` would.

    ``writer`` is an open rosbags Writer that ``supports`` says is fit.
    """
    if not sizes.size:
        return
    storage = writer.storage
    ends = np.cumsum(sizes)
    first = 0
    while first < sizes.size:
        before = int(ends[first - 1]) if first else 0
        ends_in_chunk = ends[first:] - before + storage.chunk.bio.tell()
        count = min(int(np.searchsorted(ends_in_chunk, CHUNK_BYTES, side='right')) + 1,
                    sizes.size - first)
        span = slice(first, first + count)
        _add(storage, records[before:int(ends[first + count - 1])], channels[span],
             log_ns[span], ends_in_chunk[:count] - sizes[span])
        first += count
    for channel, count in zip(*np.unique(channels, return_counts=True)):
        writer.counts[int(channel)] += int(count)
        storage.channel_stats[int(channel)] += int(count)
    low, high = int(log_ns.min()), int(log_ns.max())
    writer.min_timestamp, writer.max_timestamp = (min(writer.min_timestamp, low),
                                                  max(writer.max_timestamp, high))
    storage.message_start_time, storage.message_end_time = (
        min(storage.message_start_time, low), max(storage.message_end_time, high))


def _add(storage, records: np.ndarray, channels, log_ns, offsets) -> None:
    """Add records (offsets within the chunk) to the pending chunk; close it once past size."""
    chunk = storage.chunk
    chunk.message_start_time = min(chunk.message_start_time, int(log_ns.min()))
    chunk.message_end_time = max(chunk.message_end_time, int(log_ns.max()))
    chunk.bio.write(records.data)
    unique, first_seen = np.unique(channels, return_index=True)
    entries = {}
    for channel in unique[np.argsort(first_seen)]:  # rosbags indexes them in this order
        mine = channels == channel
        entries[int(channel)] = np.stack([log_ns[mine], offsets[mine].astype(np.uint64)], 1)
    if chunk.bio.tell() <= CHUNK_BYTES:  # stays pending: entries as rosbags keeps them
        for channel, pairs in entries.items():
            chunk.msgs[channel] += list(map(tuple, pairs.tolist()))
        return
    for channel, pairs in entries.items():
        kept = chunk.msgs.get(channel)
        chunk.msgs[channel] = np.concatenate([np.array(kept, dtype=np.uint64).reshape(-1, 2),
                                              pairs]) if kept else pairs
    _close_chunk(storage)


def close_pending(writer) -> None:
    """Close the writer's pending chunk as its ``close`` would, index entries in bulk."""
    if writer.storage.chunk.bio.tell():
        _close_chunk(writer.storage)


def _close_chunk(storage) -> None:
    """Close the pending chunk exactly as ``McapWriter.close_chunk`` (no compression, no CRC).

    The chunk's records go to the file from their buffer, each message index in one write.
    """
    chunk, bio = storage.chunk, storage.bio
    size = chunk.bio.tell()
    header = BytesIO()
    write_uint64(header, chunk.message_start_time)
    write_uint64(header, chunk.message_end_time)
    write_uint64(header, size)
    write_uint32(header, 0)
    write_string(header, storage.compression)
    write_uint64(header, size)
    chunk_start = bio.tell()
    bio.write(b'\x06')
    write_uint64(bio, header.tell() + size)
    bio.write(header.getbuffer())
    with chunk.bio.getbuffer() as data:
        bio.write(data)
    chunk_end = bio.tell()
    offsets = []
    for channel, pairs in chunk.msgs.items():
        offsets.append((channel, bio.tell()))
        entries = np.asarray(pairs, dtype='<u8').tobytes()
        record = BytesIO()
        write_uint16(record, channel)
        write_uint32(record, len(entries))
        record.write(entries)
        write_record(bio, 0x07, record)
    index = BytesIO()
    for value in (chunk.message_start_time, chunk.message_end_time, chunk_start,
                  chunk_end - chunk_start):
        write_uint64(index, value)
    write_uint32(index, len(offsets) * 10)
    for channel, offset in offsets:
        write_uint16(index, channel)
        write_uint64(index, offset)
    write_uint64(index, bio.tell() - chunk_end)
    write_string(index, storage.compression)
    write_uint64(index, size)
    write_uint64(index, size)
    storage.chunks.append(index)
    storage.chunk = PendingChunk(2**63 - 1, 0, BytesIO(), defaultdict(list))


def channel_messages(storage, channel_ids) -> tuple[list, list] | None:
    """Return (log times, serialized bytes) of a storage's messages on ``channel_ids``.

    In the order rosbags' ``McapReader.messages`` yields them: by log time, ties in file
    order. None if ``storage`` is no McapReader (read it message by message then).
    """
    if not isinstance(storage, McapReader):
        return None
    times, parts, keys = [], [], []
    for number, chunk in enumerate(storage.chunks):
        offsets = [chunk.message_index_offsets[c] for c in channel_ids
                   if c in chunk.message_index_offsets]
        if not offsets:
            continue
        entries = np.concatenate([_index_entries(storage.bio, offset) for offset in offsets])
        raw = _chunk_data(storage.bio, chunk)
        starts = entries['offset'].astype(np.int64)
        lengths = np.frombuffer(raw, np.uint8)[starts[:, None] + np.arange(1, 9)].copy().view(
            '<u8')[:, 0].astype(np.int64)
        parts += [raw[start + MESSAGE.itemsize:start + 9 + length]
                  for start, length in zip(starts.tolist(), lengths.tolist())]
        times.append(entries['log_time'])
        keys.append(np.stack([entries['log_time'], np.full(starts.size, number), starts]))
    if not parts:
        return [], []
    log_time, chunk, start = np.concatenate(keys, axis=1)
    order = np.lexsort((start, chunk, log_time)).tolist()
    times = np.concatenate(times)
    return times[order].astype(np.int64).tolist(), [parts[k] for k in order]


def _index_entries(bio, offset: int) -> np.ndarray:
    """Return the entries of the message index record at ``offset``."""
    bio.seek(offset + 9 + 2)  # opcode, record length, channel id
    (size,) = deserialize_uint32(read_exact(bio, 4))
    return np.frombuffer(read_exact(bio, size), dtype=INDEX_ENTRY)


def _chunk_data(bio, chunk) -> bytes:
    """Return a chunk's uncompressed records, checked as rosbags checks them."""
    bio.seek(chunk.chunk_start_offset + 9 + 24)
    (crc,) = deserialize_uint32(read_exact(bio, 4))
    bio.seek(chunk.chunk_start_offset + 9 + 40 + len(chunk.compression))
    return decompress(read_exact(bio, chunk.compressed_size), chunk.compression,
                      chunk.uncompressed_size, crc)
