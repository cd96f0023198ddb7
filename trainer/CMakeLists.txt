# The offline trainer (trainer issue).
