;; Every LISP filter run of one cross-check in one SBCL (run.sh): the thesis's code loaded once,
;; as run-filter.lisp loads it, then `run` (navigation-filter.lisp: a fresh filter each time)
;; once per line of the job file, fields separated by tabs:
;;   MISSION OUT ANGLE KB K4 K3 VARIANT     (VARIANT: new | old)
;; A run that signals an error is named on standard error and leaves no output; the others go on.
(setf *read-default-float-format* 'single-float)
(load "robot-kinematics.lisp") (load "navigation-filter.lisp")
(defun fields (line)
  (loop for start = 0 then (1+ end)
        for end = (position #\Tab line :start start)
        collect (subseq line start end)
        while end))
(with-open-file (jobs (second sb-ext:*posix-argv*))
  (loop for line = (read-line jobs nil) while line do
    (destructuring-bind (mission out angle kb k4 k3 variant) (fields line)
      (handler-case
          (run mission out (read-from-string angle) (read-from-string kb) (read-from-string k4)
               (read-from-string k3) (string= variant "old"))
        (error (e) (format *error-output* "~A: ~A~%" line e))))))
