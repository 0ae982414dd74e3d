"""The novelty archive: fixed capacity, a fill count, random replacement once full."""
from __future__ import annotations

import flax.struct
import jax
import jax.numpy as jnp


@flax.struct.dataclass
class Archive:
    desc: jnp.ndarray  # [cap, D]
    masks: jnp.ndarray  # [cap, C]
    count: jnp.ndarray  # [] number of insertions so far (entries filled = min(count, cap))

    @classmethod
    def empty(cls, capacity: int, dim: int, n_comp: int) -> "Archive":
        return cls(desc=jnp.zeros((capacity, dim)), masks=jnp.zeros((capacity, n_comp), bool), count=jnp.zeros((), jnp.int32))

    @property
    def capacity(self) -> int:
        return self.desc.shape[0]

    def filled(self):
        """[cap] mask of occupied slots."""
        return jnp.arange(self.capacity) < self.count


def archive_add(key, archive: Archive, desc, masks) -> Archive:
    """Inserts rows ``desc`` [n, D] / ``masks`` [n, C]: into free slots while there are any, then over
    uniformly random occupied slots. The archive never exceeds its capacity."""
    cap = archive.capacity
    n = desc.shape[0]
    pos = archive.count + jnp.arange(n)
    rand = jax.random.randint(key, (n,), 0, cap)
    slot = jnp.where(pos < cap, pos, rand)
    return archive.replace(desc=archive.desc.at[slot].set(desc), masks=archive.masks.at[slot].set(masks),
                           count=archive.count + n)
